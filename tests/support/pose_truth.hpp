#pragma once
// Marker observations and true marker poses from the synthetic world's ground truth, for the
// 3D estimation tests and benchmark: pixels are the exact projections of the true dot positions
// (geometry::PinholeCamera::project), optionally with Gaussian noise.

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "papertrack/estimation/observation.hpp"
#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/ground_truth.hpp"
#include "papertrack/sim/scenario.hpp"

namespace papertrack::testing {

inline const markers::SheetLayout& standard_layout() {
  static const markers::SheetLayout layout = markers::SheetLayout::make(markers::SheetSpec{});
  return layout;
}

inline const std::vector<geometry::PinholeCamera>& default_cameras() {
  static const std::vector<geometry::PinholeCamera> cameras =
      geometry::make_default_rig().cameras();
  return cameras;
}

/// A scenario's world at time t with its ground truth for the default rig.
struct TruthScene {
  sim::WorldState state;
  sim::FrameTruth truth;
};

/// The scenario's world at t_s and its truth in the default cameras.
inline TruthScene truth_scene(const sim::Scenario& scenario, double t_s) {
  TruthScene scene;
  scene.state = scenario.at(t_s);
  scene.truth = sim::compute_ground_truth(scene.state, standard_layout(), default_cameras());
  return scene;
}
inline TruthScene truth_scene(const char* scenario, std::uint32_t seed, double t_s = 0.0) {
  return truth_scene(*sim::make_scenario(scenario, seed), t_s);
}

/// The ids of the standard layout's markers whose (col + row) has this parity: every other one,
/// as a checkerboard.
inline std::vector<int> checkerboard_ids(int parity) {
  std::vector<int> ids;
  for (const auto& m : standard_layout().markers())
    if ((m.col + m.row) % 2 == parity) ids.push_back(m.id);
  return ids;
}

/// The true marker frame: origin at the marker centre on the surface, x and y the surface's
/// tangents along paper x and y (orthonormalised), z = x cross y (out of the back face).
inline geometry::Pose3 true_world_T_marker(const sim::WorldState& state,
                                           const markers::PlacedMarker& marker) {
  const double x = marker.center_mm.x, y = marker.center_mm.y, h = 0.5;
  const Eigen::Vector3d dx = state.sheet.point_m(x + h, y) - state.sheet.point_m(x - h, y);
  const Eigen::Vector3d dy = state.sheet.point_m(x, y + h) - state.sheet.point_m(x, y - h);
  const Eigen::Vector3d ex = dx.normalized();
  const Eigen::Vector3d ez = ex.cross(dy).normalized();
  geometry::Pose3 pose = geometry::Pose3::Identity();
  pose.linear().col(0) = ex;
  pose.linear().col(1) = ez.cross(ex);
  pose.linear().col(2) = ez;
  pose.translation() = state.sheet.point_m(x, y);
  return pose;
}

inline double rotation_error_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / M_PI;
}

struct ObservationOptions {
  double noise_px = 0.0;
  std::uint32_t seed = 1;
  /// Only markers the camera sees fully (every point visible on one face).
  bool fully_visible_only = true;
};

/// Every camera's observation of every marker it sees, from the truth's world dot positions.
inline std::vector<estimation::MarkerObservation> observations_from_truth(
    const sim::FrameTruth& truth, const ObservationOptions& options = {}) {
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const auto& cameras = default_cameras();
  std::vector<estimation::MarkerObservation> out;
  for (std::size_t c = 0; c < truth.cameras.size(); ++c) {
    for (std::size_t m = 0; m < truth.markers.size(); ++m) {
      const sim::MarkerView& view = truth.cameras[c].markers[m];
      if (options.fully_visible_only && !view.fully_visible) continue;
      const sim::MarkerTruth& mt = truth.markers[m];
      const markers::PlacedMarker* placed = standard_layout().find(mt.marker_id);
      estimation::MarkerObservation obs;
      obs.camera_index = c;
      obs.marker_id = mt.marker_id;
      obs.center_paper_mm = {placed->center_mm.x, placed->center_mm.y};
      for (std::size_t p = mt.first_point; p < mt.first_point + mt.point_count; ++p) {
        const sim::TruthPoint& tp = truth.points[p];
        if (tp.kind != sim::TruthPointKind::kDot) continue;
        if (!options.fully_visible_only && !truth.cameras[c].points[p].visible()) continue;
        const std::optional<Eigen::Vector2d> px = cameras[c].project(tp.world_m);
        if (!px) continue;
        const Eigen::Vector2d noisy =
            *px + options.noise_px * Eigen::Vector2d(noise(rng), noise(rng));
        obs.dots.push_back({tp.bar, tp.index, {tp.paper_mm.x, tp.paper_mm.y}, noisy});
      }
      if (!obs.dots.empty()) out.push_back(std::move(obs));
    }
  }
  return out;
}

/// Observations as the tracker takes them in: dot identities and pixels only (the tracker looks
/// the paper positions up); with `camera`, only that camera's markers.
inline std::vector<estimation::MarkerPixels> pixels_of(
    std::span<const estimation::MarkerObservation> observations,
    std::optional<std::size_t> camera = std::nullopt) {
  std::vector<estimation::MarkerPixels> out;
  for (const estimation::MarkerObservation& m : observations) {
    if (camera && m.camera_index != *camera) continue;
    estimation::MarkerPixels& pixels = out.emplace_back();
    pixels.camera_index = m.camera_index;
    pixels.marker_id = m.marker_id;
    for (const estimation::DotObservation& d : m.dots)
      pixels.dots.push_back({d.bar, d.index, d.pixel_px});
  }
  return out;
}

/// True world positions of a marker's dots, by (bar, index) key.
inline std::map<int, Eigen::Vector3d> true_dots(const sim::FrameTruth& truth, int marker_id) {
  std::map<int, Eigen::Vector3d> out;
  for (const sim::MarkerTruth& mt : truth.markers) {
    if (mt.marker_id != marker_id) continue;
    for (std::size_t p = mt.first_point; p < mt.first_point + mt.point_count; ++p) {
      const sim::TruthPoint& tp = truth.points[p];
      if (tp.kind == sim::TruthPointKind::kDot) {
        out[estimation::dot_key(tp.bar, tp.index)] = tp.world_m;
      }
    }
  }
  return out;
}

}  // namespace papertrack::testing
