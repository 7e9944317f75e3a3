#pragma once
// Model inputs from the synthetic world's ground truth (tests/support/pose_truth.hpp): every dot a
// camera sees as a world ray through its (noisy) pixel, and the marker poses the estimator makes of
// the same observations, for the paper models' tests and benchmarks.

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "papertrack/estimation/pose_estimator.hpp"
#include "papertrack/models/paper_model.hpp"
#include "pose_truth.hpp"  // same folder: usable without tests/ on the include path

namespace papertrack::testing {

/// Every dot of the observations as a world ray of the default rig's camera.
inline std::vector<models::DotRay> dot_rays(std::span<const estimation::MarkerObservation> obs) {
  const auto& cameras = default_cameras();
  std::vector<models::DotRay> rays;
  for (const estimation::MarkerObservation& m : obs) {
    const geometry::PinholeCamera& camera = cameras[m.camera_index];
    const double focal_px = 0.5 * (camera.intrinsics().fx + camera.intrinsics().fy);
    for (const estimation::DotObservation& d : m.dots) {
      const geometry::Ray3 ray = camera.back_project(d.pixel_px);
      rays.push_back({m.marker_id, d.bar, d.index, d.paper_mm, m.camera_index, ray.origin,
                      ray.direction, focal_px});
    }
  }
  return rays;
}

/// One frame's model input, owning what ModelInput points at.
struct ModelFrame {
  TruthScene scene;
  std::vector<estimation::MarkerObservation> observations;
  std::vector<estimation::MarkerPose> poses;
  std::vector<models::DotRay> rays;

  models::ModelInput input() const { return {scene.state.time_s, poses, rays}; }
};

/// The frame of a scene with pixel noise; markers whose id is in `hidden` are left out of every
/// camera (as if covered).
inline ModelFrame model_frame(TruthScene scene, double noise_px, std::uint32_t seed,
                              const std::vector<int>& hidden = {}) {
  ModelFrame f;
  f.scene = std::move(scene);
  ObservationOptions o;
  o.noise_px = noise_px;
  o.seed = seed;
  f.observations = observations_from_truth(f.scene.truth, o);
  std::erase_if(f.observations, [&](const estimation::MarkerObservation& m) {
    return std::find(hidden.begin(), hidden.end(), m.marker_id) != hidden.end();
  });
  estimation::PoseEstimator estimator(default_cameras());
  const auto poses = estimator.estimate(f.observations);
  f.poses.assign(poses.begin(), poses.end());
  f.rays = dot_rays(f.observations);
  return f;
}

/// RMS distance (m) of a surface's nodes from the true sheet at the same paper points.
inline double surface_rms_error_m(const models::SurfaceGrid& grid, const sim::WorldState& truth) {
  double sum = 0.0;
  for (std::size_t i = 0; i < grid.nodes_m.size(); ++i) {
    sum += (grid.nodes_m[i] - truth.sheet.point_m(grid.paper_mm[i].x(), grid.paper_mm[i].y()))
               .squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(grid.nodes_m.size()));
}

/// Largest relative deviation of the grid's structural edges from their paper lengths.
inline double max_edge_strain(const models::SurfaceGrid& grid) {
  double worst = 0.0;
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r * grid.cols + c);
      for (const std::size_t j : {i + 1, i + static_cast<std::size_t>(grid.cols)}) {
        if ((j == i + 1 && c + 1 >= grid.cols) || j >= grid.nodes_m.size()) continue;
        const double paper = (grid.paper_mm[i] - grid.paper_mm[j]).norm() * 1e-3;
        const double world = (grid.nodes_m[i] - grid.nodes_m[j]).norm();
        worst = std::max(worst, std::abs(world / paper - 1.0));
      }
    }
  }
  return worst;
}

}  // namespace papertrack::testing
