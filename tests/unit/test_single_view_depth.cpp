// Markers one camera sees (issue 14, item 3): their single-view poses are poorly determined along
// the optical axis; models::with_single_view_depths moves them along the ray to the depth their
// multi-view neighbours give, and every model uses that.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "papertrack/models/make_model.hpp"
#include "papertrack/models/single_view_depth.hpp"
#include "papertrack/sim/ground_truth.hpp"
#include "papertrack/sim/sheet_shapes.hpp"
#include "support/dot_rays.hpp"

namespace papertrack::models {
namespace {

using testing::standard_layout;

// A sheet curled up at one end (radius 90 mm over the last 120 mm of its long side), either
// face up.
testing::TruthScene curled_scene(markers::Face face) {
  const markers::SheetSpec& spec = standard_layout().spec();
  const double w = spec.width_mm, h = spec.height_mm;
  sim::GeneratorBend bend;
  bend.origin_mm = {0.5 * w, h - 120.0};
  bend.across_angle_rad = 0.5 * M_PI;
  const double up = face == markers::Face::kFront ? 1.0 : -1.0;
  bend.profile = sim::BendProfile({{0.0, 200.0, up / 90.0}});
  testing::TruthScene scene;
  scene.state.sheet =
      sim::bent_mesh(w, h, 43, 60, sim::table_placement(w, h, -0.03, 0.02, 2.5, face), bend);
  sim::rest_on_table(scene.state.sheet);
  scene.truth =
      sim::compute_ground_truth(scene.state, standard_layout(), testing::default_cameras());
  return scene;
}

// The frame with every other marker (a checkerboard) left to the one camera that sees it most
// obliquely: single-view poses among multi-view neighbours.
testing::ModelFrame one_camera_for_every_other(testing::TruthScene scene,
                                               std::vector<int>& single) {
  testing::ModelFrame f = testing::model_frame(std::move(scene), 0.5, 5);
  std::map<int, std::size_t> keep;  // marker id -> camera kept
  for (const int id : testing::checkerboard_ids(0)) {
    std::size_t best = SIZE_MAX;
    double worst_cos = 2.0;
    for (const auto& o : f.observations) {
      if (o.marker_id != id) continue;
      const auto& camera = testing::default_cameras()[o.camera_index];
      const geometry::Pose3 t =
          testing::true_world_T_marker(f.scene.state, *standard_layout().find(id));
      const Eigen::Vector3d to_camera = (camera.position_world() - t.translation()).normalized();
      const double c = std::abs(to_camera.dot(t.linear().col(2)));
      if (c < worst_cos) worst_cos = c, best = o.camera_index;
    }
    if (best != SIZE_MAX) keep[id] = best;
  }
  std::erase_if(f.observations, [&](const estimation::MarkerObservation& o) {
    const auto it = keep.find(o.marker_id);
    return it != keep.end() && it->second != o.camera_index;
  });
  estimation::PoseEstimator estimator(testing::default_cameras());  // owns the poses
  const auto poses = estimator.estimate(f.observations);
  f.poses.assign(poses.begin(), poses.end());
  f.rays = testing::dot_rays(f.observations);
  single.clear();
  for (const auto& p : f.poses)
    if (p.source == estimation::PoseSource::kSingleView) single.push_back(p.marker_id);
  return f;
}

// Largest centre error (m) of these markers in the poses, or in a model state.
double worst_centre_error_m(std::span<const estimation::MarkerPose> poses,
                            const std::vector<int>& ids, const sim::WorldState& truth) {
  double worst = 0.0;
  for (const auto& p : poses) {
    if (std::find(ids.begin(), ids.end(), p.marker_id) == ids.end()) continue;
    const auto* m = standard_layout().find(p.marker_id);
    worst = std::max(worst,
                     (p.center_m() - truth.sheet.point_m(m->center_mm.x, m->center_mm.y)).norm());
  }
  return worst;
}
double worst_centre_error_m(const PaperState& state, const std::vector<int>& ids,
                            const sim::WorldState& truth) {
  double worst = 0.0;
  for (const auto& s : state.markers) {
    if (std::find(ids.begin(), ids.end(), s.id) == ids.end()) continue;
    const auto* m = standard_layout().find(s.id);
    worst = std::max(worst, (s.world_T_marker.translation() -
                             truth.sheet.point_m(m->center_mm.x, m->center_mm.y))
                                .norm());
  }
  return worst;
}

TEST(SingleViewDepth, MovesSingleViewPosesAlongTheirRayToTheNeighboursDepth) {
  for (const markers::Face face : {markers::Face::kFront, markers::Face::kBack}) {
    std::vector<int> single;
    const testing::ModelFrame f = one_camera_for_every_other(curled_scene(face), single);
    ASSERT_GE(single.size(), 10u);
    std::vector<estimation::MarkerPose> fused;
    const ModelInput input = with_single_view_depths(f.input(), standard_layout(), fused);
    const double before = worst_centre_error_m(f.poses, single, f.scene.state);
    const double after = worst_centre_error_m(input.poses, single, f.scene.state);
    std::printf("face %d: %zu single-view poses, worst centre %.2f mm -> %.2f mm\n",
                static_cast<int>(face), single.size(), before * 1e3, after * 1e3);
    EXPECT_LE(after, 3.0e-3);
    // Multi-view poses untouched.
    for (std::size_t k = 0; k < f.poses.size(); ++k)
      if (f.poses[k].source == estimation::PoseSource::kMultiView) {
        EXPECT_EQ(f.poses[k].world_T_marker.matrix(), input.poses[k].world_T_marker.matrix());
      }
  }
}

TEST(SingleViewDepth, EveryModelPlacesSingleViewMarkersWithinThreeMillimetres) {
  for (const markers::Face face : {markers::Face::kFront, markers::Face::kBack}) {
    std::vector<int> single;
    const testing::ModelFrame f = one_camera_for_every_other(curled_scene(face), single);
    for (const ModelKind kind : {ModelKind::kSoftMax, ModelKind::kPhysics, ModelKind::kIsometric}) {
      for (const bool enabled : {true, false}) {
        ModelOptions options;
        options.softmax.single_view_depth.enabled = enabled;
        options.physics.single_view_depth.enabled = enabled;
        options.isometric.single_view_depth.enabled = enabled;
        const auto model = make_model(kind, standard_layout(), options);
        for (int k = 0; k < 3; ++k)
          model->update(f.input());
        const double e = worst_centre_error_m(model->state(), single, f.scene.state);
        std::printf("face %d %s %s: worst single-view centre %.2f mm\n", static_cast<int>(face),
                    std::string(to_string(kind)).c_str(), enabled ? "fused" : "as posed", e * 1e3);
        if (enabled) {
          EXPECT_LE(e, 3.0e-3) << to_string(kind);
        }
      }
    }
  }
}

}  // namespace
}  // namespace papertrack::models
