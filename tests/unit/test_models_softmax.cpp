// The soft-max model (paper eq. 1) against the synthetic world's ground truth.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "papertrack/evaluation/model_error.hpp"
#include "papertrack/models/softmax_model.hpp"
#include "support/dot_rays.hpp"

namespace papertrack {
namespace {

using testing::checkerboard_ids;
using testing::model_frame;
using testing::standard_layout;
using testing::truth_scene;

TEST(SoftMaxModel, FlatSheetWithinAMillimetre) {
  const auto frame = model_frame(truth_scene("flat", 1), 0.2, 1);
  ASSERT_EQ(frame.poses.size(), 30u);
  models::SoftMaxModel model(standard_layout());
  const models::PaperState& s = model.update(frame.input());
  EXPECT_TRUE(s.initialised);
  EXPECT_FALSE(s.stale);
  EXPECT_EQ(s.kind, models::ModelKind::kSoftMax);
  const auto e = evaluation::model_error(s, frame.scene.state.sheet, standard_layout());
  EXPECT_LT(e.surface_rms_mm, 0.5);
  EXPECT_LT(e.surface_max_mm, 1.0);
  EXPECT_LT(e.center_rms_mm, 0.3);
  EXPECT_EQ(e.seen_markers, 30);
  EXPECT_EQ(s.face_up, markers::Face::kFront);
  EXPECT_LT(s.residual_rms_m, 0.5e-3);
  EXPECT_EQ(s.updates, 1u);
  EXPECT_GT(s.update_duration_s, 0.0);
}

TEST(SoftMaxModel, BentSheetsWithinBounds) {
  // Measured (docs/models.md): cylinder 0.7 mm, s_bend 0.6 mm RMS with every marker seen.
  for (const char* scenario : {"cylinder", "s_bend"}) {
    const auto frame = model_frame(truth_scene(scenario, 1), 0.2, 1);
    models::SoftMaxModel model(standard_layout());
    const auto e = evaluation::model_error(model.update(frame.input()), frame.scene.state.sheet,
                                           standard_layout());
    EXPECT_LT(e.surface_rms_mm, 1.5) << scenario;
    EXPECT_LT(e.surface_max_mm, 6.0) << scenario;
    EXPECT_LT(e.center_rms_mm, 0.6) << scenario;
  }
}

TEST(SoftMaxModel, SigmaTradesSmoothnessForPlanarity) {
  // A larger bandwidth blends distant planes into the surface: worse on a bent sheet.
  const auto frame = model_frame(truth_scene("cylinder", 1), 0.0, 1);
  models::SoftMaxModel sharp(standard_layout(), {.sigma_mm = 15.0});
  models::SoftMaxModel blurred(standard_layout(), {.sigma_mm = 80.0});
  const auto e_sharp = evaluation::model_error(sharp.update(frame.input()), frame.scene.state.sheet,
                                               standard_layout());
  const auto e_blurred = evaluation::model_error(blurred.update(frame.input()),
                                                 frame.scene.state.sheet, standard_layout());
  EXPECT_LT(e_sharp.surface_rms_mm * 2, e_blurred.surface_rms_mm);
}

TEST(SoftMaxModel, HiddenMarkersKeepTheirLastPose) {
  const auto& layout = standard_layout();
  const auto first = model_frame(truth_scene("flat", 1), 0.2, 1);
  const std::vector<int> hidden = checkerboard_ids(0);
  const auto second = model_frame(truth_scene("cylinder", 1), 0.2, 2, hidden);
  models::SoftMaxModel model(layout);
  const std::vector<models::MarkerState> before = model.update(first.input()).markers;
  const models::PaperState& s = model.update(second.input());
  ASSERT_EQ(s.markers.size(), before.size());
  int kept = 0;
  for (std::size_t i = 0; i < s.markers.size(); ++i) {
    const bool is_hidden = std::find(hidden.begin(), hidden.end(), s.markers[i].id) != hidden.end();
    EXPECT_EQ(s.markers[i].seen, !is_hidden) << s.markers[i].id;
    if (is_hidden) {
      EXPECT_TRUE(s.markers[i].world_T_marker.isApprox(before[i].world_T_marker, 0))
          << s.markers[i].id;
      ++kept;
    } else {
      // Seen markers moved to the cylinder's (they differ from the flat frame's).
      EXPECT_GT((s.markers[i].world_T_marker.translation() - before[i].world_T_marker.translation())
                    .norm(),
                1e-3);
    }
  }
  EXPECT_EQ(kept, static_cast<int>(hidden.size()));
}

TEST(SoftMaxModel, BadInputKeepsTheStateAndSaysStale) {
  const auto& layout = standard_layout();
  const auto frame = model_frame(truth_scene("s_bend", 1), 0.2, 1);
  models::SoftMaxModel model(layout);
  // Before any data: stale and not initialised.
  EXPECT_TRUE(model.update({}).stale);
  EXPECT_FALSE(model.state().initialised);
  const std::vector<Eigen::Vector3d> good = model.update(frame.input()).surface.nodes_m;

  const auto expect_unchanged = [&](const models::ModelInput& input, const char* what) {
    const models::PaperState& s = model.update(input);
    EXPECT_TRUE(s.stale) << what;
    EXPECT_TRUE(s.initialised) << what;
    EXPECT_EQ(s.surface.nodes_m, good) << what;
    EXPECT_EQ(s.updates, 1u) << what;
  };
  expect_unchanged({}, "empty");

  std::vector<estimation::MarkerPose> nan_poses = frame.poses;
  for (auto& p : nan_poses)
    p.world_T_marker.translation().x() = std::numeric_limits<double>::quiet_NaN();
  expect_unchanged({1.0, nan_poses, {}}, "NaN translation");

  std::vector<estimation::MarkerPose> nan_dots = frame.poses;
  for (auto& p : nan_dots)
    p.dots.front().world_m.y() = std::numeric_limits<double>::infinity();
  expect_unchanged({1.0, nan_dots, {}}, "non-finite dots");

  std::vector<estimation::MarkerPose> unknown = frame.poses;
  for (auto& p : unknown)
    p.marker_id += 100000;
  expect_unchanged({1.0, unknown, {}}, "unknown ids");

  std::vector<estimation::MarkerPose> not_rotation = frame.poses;
  for (auto& p : not_rotation)
    p.world_T_marker.linear() *= 2.0;
  expect_unchanged({1.0, not_rotation, {}}, "scaled rotation");

  expect_unchanged({std::numeric_limits<double>::quiet_NaN(), frame.poses, {}}, "NaN time");

  // Good data again: fresh.
  EXPECT_FALSE(model.update(frame.input()).stale);
  model.reset();
  EXPECT_FALSE(model.state().initialised);
}

TEST(SoftMaxModel, FlippedSheetHasItsBackUp) {
  const auto& layout = standard_layout();
  const auto frame = model_frame(truth_scene("flipped", 1), 0.2, 1);
  ASSERT_GE(frame.poses.size(), 20u);
  models::SoftMaxModel model(layout);
  const models::PaperState& s = model.update(frame.input());
  EXPECT_EQ(s.face_up, markers::Face::kBack);
  // The frame's origin is the true paper centre, its z the true front normal.
  const auto& sheet = frame.scene.state.sheet;
  EXPECT_LT((s.world_T_sheet.translation() - sheet.point_m(105, 148.5)).norm(), 1e-3);
  EXPECT_GT(s.world_T_sheet.linear().col(2).dot(sheet.front_normal(105, 148.5)), 0.999);
  // x along the long edge (paper y).
  const Eigen::Vector3d long_edge =
      (sheet.point_m(105, 200) - sheet.point_m(105, 100)).normalized();
  EXPECT_GT(s.world_T_sheet.linear().col(0).dot(long_edge), 0.999);
}

}  // namespace
}  // namespace papertrack
