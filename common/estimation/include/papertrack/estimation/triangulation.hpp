#pragma once
// Triangulation of one point seen by several calibrated cameras: linear least squares on the
// undistorted rays, then refined on the reprojection error through the lens distortion.

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "papertrack/geometry/camera.hpp"

namespace papertrack::estimation {

/// A pixel in one camera of a rig.
struct CameraPixel {
  std::size_t camera_index = 0;
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();
};

struct TriangulationOptions {
  /// Gauss-Newton steps on the reprojection error after the linear solution; 0 keeps it.
  int refine_iterations = 3;
  /// Rays closer to parallel than this (the widest pair) give no depth: refused.
  double min_ray_angle_rad = 0.01;
};

struct TriangulatedPoint {
  Eigen::Vector3d world_m = Eigen::Vector3d::Zero();
  double rms_px = 0.0;  // reprojection error over its views
  int views = 0;
};

/// The point seen at these pixels. Linear step: each view contributes the two rows of
/// x (r3.X + t3) = r1.X + t1, y (r3.X + t3) = r2.X + t2 (camera_T_world rows r, translation t,
/// (x, y) the undistorted normalised pixel), solved for X in the least-squares sense (the
/// inhomogeneous DLT: the point is at a finite distance). Nothing with fewer than two views, a
/// camera index out of range, a non-finite pixel, rays closer to parallel than
/// min_ray_angle_rad, or a point behind one of the cameras.
std::optional<TriangulatedPoint> triangulate(const std::vector<geometry::PinholeCamera>& cameras,
                                             std::span<const CameraPixel> views,
                                             const TriangulationOptions& options = {});

}  // namespace papertrack::estimation
