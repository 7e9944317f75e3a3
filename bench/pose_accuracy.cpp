// Accuracy of 3D estimation (docs/estimation.md), against the synthetic world's ground truth on
// the default rig. Prints the markdown tables of docs/estimation.md:
//   1. flat sheets, exact projections plus Gaussian pixel noise: single view and multi view;
//   2. every scenario, the same synthetic pixels at 0.2 px;
//   3. every scenario rendered by sim::MeshRenderer, detected by vision::MarkerDetector;
//   4. one view of each marker seen three or more times moved by 20 px.
//
//   build/bench/pose_accuracy [SEEDS]     (default 4)
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "papertrack/estimation/absolute_orientation.hpp"
#include "papertrack/estimation/from_detections.hpp"
#include "papertrack/estimation/planar_pose.hpp"
#include "papertrack/estimation/pose_estimator.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "support/pose_truth.hpp"

namespace {

using namespace papertrack;
using namespace papertrack::estimation;
using testing::default_cameras;
using testing::standard_layout;

struct Stat {
  int n = 0;
  double sq = 0, max = 0;
  void add(double v) {
    ++n;
    sq += v * v;
    max = std::max(max, v);
  }
  double rms() const { return n ? std::sqrt(sq / n) : 0.0; }
};

// A marker's errors against the surface (centre point, tangent frame) and against the best
// plane through its true dots (the rigid fit of its planar model: what a planar marker can give).
struct MarkerErrors {
  Stat center_mm, angle_deg, plane_center_mm, plane_angle_deg, dots_mm;
  Stat multi_center_mm, multi_angle_deg, single_center_mm, single_angle_deg;
  int poses = 0, multi = 0, flips = 0;

  void add(const MarkerPose& p, const testing::TruthScene& scene) {
    const markers::PlacedMarker& placed = *standard_layout().find(p.marker_id);
    const geometry::Pose3 surface = testing::true_world_T_marker(scene.state, placed);
    const std::map<int, Eigen::Vector3d> dots = testing::true_dots(scene.truth, p.marker_id);
    std::vector<Eigen::Vector3d> model, world;
    for (const markers::PlacedDot& d : placed.dots) {
      model.push_back(
          marker_point_m({d.center_mm.x, d.center_mm.y}, {placed.center_mm.x, placed.center_mm.y}));
      world.push_back(dots.at(dot_key(d.bar, d.index)));
    }
    const geometry::Pose3 plane = *fit_rigid_transform(model, world);
    ++poses;
    multi += p.source == PoseSource::kMultiView;
    const double a = testing::rotation_error_deg(p.world_T_marker.linear(), surface.linear());
    flips += a > 10;
    const double c = (p.center_m() - surface.translation()).norm() * 1e3;
    center_mm.add(c);
    angle_deg.add(a);
    (p.source == PoseSource::kMultiView ? multi_center_mm : single_center_mm).add(c);
    (p.source == PoseSource::kMultiView ? multi_angle_deg : single_angle_deg).add(a);
    plane_center_mm.add((p.center_m() - plane.translation()).norm() * 1e3);
    plane_angle_deg.add(testing::rotation_error_deg(p.world_T_marker.linear(), plane.linear()));
    for (const EstimatedDot& d : p.dots) {
      if (d.views >= 2) dots_mm.add((d.world_m - dots.at(dot_key(d.bar, d.index))).norm() * 1e3);
    }
  }
};

std::vector<double> times_of(const sim::Scenario& s) {
  const double d = s.duration_s();
  return d > 0 ? std::vector<double>{0.0, 0.5 * d, d} : std::vector<double>{0.0};
}

void flat_table(int seeds) {
  std::printf(
      "| pixel noise | single view: position RMS / max | angle RMS / max | > 10 deg | multi view "
      "(absolute orientation): centre RMS / max | angle RMS | + joint refinement: centre RMS / "
      "max | angle RMS / max | dots RMS |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  EstimatorOptions paper;
  paper.multi_view_refine.method = RefineMethod::kNone;
  for (double noise : {0.05, 0.1, 0.2, 0.3}) {
    Stat sv_pos, sv_ang;
    int sv = 0, sv_flips = 0;
    MarkerErrors fused, plain;
    PoseEstimator estimator(default_cameras()), paper_estimator(default_cameras(), paper);
    for (int seed = 1; seed <= seeds; ++seed) {
      const testing::TruthScene scene = testing::truth_scene("flat", std::uint32_t(seed));
      testing::ObservationOptions o;
      o.noise_px = noise;
      o.seed = std::uint32_t(1000 + seed);
      const std::vector<MarkerObservation> obs = testing::observations_from_truth(scene.truth, o);
      for (const MarkerObservation& m : obs) {
        const ViewPose v = estimate_view_pose(default_cameras()[m.camera_index], m);
        if (!v.ok()) continue;
        const geometry::Pose3 truth =
            testing::true_world_T_marker(scene.state, *standard_layout().find(m.marker_id));
        const double a = testing::rotation_error_deg(v.world_T_marker.linear(), truth.linear());
        sv_pos.add((v.world_T_marker.translation() - truth.translation()).norm() * 1e3);
        sv_ang.add(a);
        ++sv;
        sv_flips += a > 10;
      }
      for (const MarkerPose& p : estimator.estimate(obs))
        fused.add(p, scene);
      for (const MarkerPose& p : paper_estimator.estimate(obs))
        plain.add(p, scene);
    }
    std::printf(
        "| %.2f px | %.2f / %.1f mm | %.1f / %.0f deg | %.0f %% | %.3f / %.3f mm | %.2f deg | %.3f "
        "/ %.3f mm | %.2f / %.2f deg | %.3f mm |\n",
        noise, sv_pos.rms(), sv_pos.max, sv_ang.rms(), sv_ang.max, 100.0 * sv_flips / sv,
        plain.center_mm.rms(), plain.center_mm.max, plain.angle_deg.rms(), fused.center_mm.rms(),
        fused.center_mm.max, fused.angle_deg.rms(), fused.angle_deg.max, fused.dots_mm.rms());
  }
}

void print_row(const std::string& name, const char* extra, const MarkerErrors& e) {
  std::printf(
      "| %s |%s %d (%d multi) | %.3f / %.2f mm | %.2f deg | %s | %s | %.3f mm | %.2f deg | %.3f mm "
      "|\n",
      name.c_str(), extra, e.poses, e.multi, e.multi_center_mm.rms(), e.multi_center_mm.max,
      e.multi_angle_deg.rms(),
      e.single_center_mm.n ? (std::to_string(e.single_center_mm.rms()).substr(0, 5) + " / " +
                              std::to_string(e.single_center_mm.max).substr(0, 5) + " mm")
                                 .c_str()
                           : "-",
      e.single_angle_deg.n
          ? (std::to_string(e.single_angle_deg.rms()).substr(0, 4) + " deg").c_str()
          : "-",
      e.plane_center_mm.rms(), e.plane_angle_deg.rms(), e.dots_mm.rms());
}

const char* kScenarioColumns =
    " poses | multi-view vs surface: centre RMS / max | angle RMS | single-view: centre RMS / max "
    "| angle RMS | all vs best plane: centre RMS | angle RMS | dots RMS |\n";

void scenario_table(int seeds) {
  std::printf("| scenario |%s|---|---:|---:|---:|---:|---:|---:|---:|---:|\n", kScenarioColumns);
  PoseEstimator estimator(default_cameras());
  for (const std::string& name : sim::scenario_names()) {
    MarkerErrors e;
    for (int seed = 1; seed <= seeds; ++seed) {
      const auto scenario = sim::make_scenario(name, std::uint32_t(seed));
      for (double t : times_of(*scenario)) {
        const testing::TruthScene scene = testing::truth_scene(*scenario, t);
        testing::ObservationOptions o;
        o.noise_px = 0.2;
        o.seed = std::uint32_t(seed);
        for (const MarkerPose& p :
             estimator.estimate(testing::observations_from_truth(scene.truth, o))) {
          e.add(p, scene);
        }
      }
    }
    print_row(name, "", e);
  }
}

void rendered_table(int seeds) {
  std::printf(
      "| scenario | seen fully by a camera |%s|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
      kScenarioColumns);
  sim::MeshRenderer renderer(standard_layout());
  vision::MarkerDetector detector;
  PoseEstimator estimator(default_cameras());
  sim::FrameEffects effects;  // as bench/world_detection_accuracy.cpp
  effects.blur_sigma_px = 0.6;
  effects.noise_sigma_grey = 2.0;
  for (const std::string& name : sim::scenario_names()) {
    MarkerErrors e;
    int seen = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      const auto scenario = sim::make_scenario(name, std::uint32_t(seed));
      for (double t : times_of(*scenario)) {
        const testing::TruthScene scene = testing::truth_scene(*scenario, t);
        std::map<int, bool> fully;
        for (const sim::CameraTruth& c : scene.truth.cameras) {
          for (const sim::MarkerView& v : c.markers)
            fully[v.marker_id] |= v.fully_visible;
        }
        for (const auto& [id, f] : fully)
          seen += f;
        std::vector<MarkerObservation> obs;
        for (std::size_t c = 0; c < default_cameras().size(); ++c) {
          const cv::Mat frame = renderer.render(scene.state, default_cameras()[c], effects,
                                                std::uint32_t(seed * 100 + int(c)));
          const auto found = detector.detect(vision::view_of(frame));
          for (MarkerObservation& m :
               make_observations(standard_layout(), pixels_from_detections(c, found))) {
            obs.push_back(std::move(m));
          }
        }
        for (const MarkerPose& p : estimator.estimate(obs))
          e.add(p, scene);
      }
    }
    char extra[32];
    std::snprintf(extra, sizeof extra, " %d |", seen);
    print_row(name, extra, e);
  }
}

void outlier_table(int seeds) {
  int markers = 0, dropped_right = 0, dropped_other = 0;
  MarkerErrors with, without;
  EstimatorOptions trusting;
  trusting.max_view_rms_px = 1e9;
  PoseEstimator estimator(default_cameras()), keep_all(default_cameras(), trusting);
  for (int seed = 1; seed <= seeds; ++seed) {
    const testing::TruthScene scene = testing::truth_scene("flat", std::uint32_t(seed));
    testing::ObservationOptions o;
    o.noise_px = 0.2;
    std::vector<MarkerObservation> obs = testing::observations_from_truth(scene.truth, o);
    std::map<int, int> views;
    for (const MarkerObservation& m : obs)
      ++views[m.marker_id];
    std::map<int, std::size_t> moved;
    std::map<int, int> seen_so_far;
    for (MarkerObservation& m : obs) {
      if (views[m.marker_id] < 3 || seen_so_far[m.marker_id]++ != 1) continue;
      for (DotObservation& d : m.dots)
        d.pixel_px.x() += 20.0;
      moved[m.marker_id] = m.camera_index;
    }
    for (const MarkerPose& p : estimator.estimate(obs)) {
      if (!moved.count(p.marker_id)) continue;
      ++markers;
      const bool right =
          p.views_dropped == 1 &&
          std::count(p.cameras_used.begin(), p.cameras_used.end(), moved[p.marker_id]) == 0;
      dropped_right += right;
      dropped_other += !right && p.views_dropped > 0;
      with.add(p, scene);
    }
    for (const MarkerPose& p : keep_all.estimate(obs)) {
      if (moved.count(p.marker_id)) without.add(p, scene);
    }
  }
  std::printf(
      "| markers with one view moved 20 px | that view dropped | another dropped | centre RMS / "
      "max, view dropped | centre RMS / max, all views kept |\n|---:|---:|---:|---:|---:|\n"
      "| %d | %d | %d | %.3f / %.3f mm | %.3f / %.3f mm |\n",
      markers, dropped_right, dropped_other, with.center_mm.rms(), with.center_mm.max,
      without.center_mm.rms(), without.center_mm.max);
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 4;
  std::printf("## 1. Flat sheets, synthetic pixels, %d seeds\n\n", seeds);
  flat_table(seeds);
  std::printf("\n## 2. Every scenario, synthetic pixels with 0.2 px noise, %d seeds\n\n", seeds);
  scenario_table(seeds);
  std::printf("\n## 3. Every scenario rendered and detected, %d seed(s)\n\n",
              std::max(1, seeds / 4));
  rendered_table(std::max(1, seeds / 4));
  std::printf("\n## 4. Outlier views, flat sheets, %d seeds\n\n", seeds);
  outlier_table(seeds);
  return 0;
}
