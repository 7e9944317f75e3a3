#pragma once
// Internal: the joint bundle adjustment of rig_calibration.cpp, the only code that sees Ceres.
//
// Unknowns per camera: intrinsics [fx fy cx cy k1 k2 p1 p2 k3] and camera_T_ref (angle-axis,
// translation; the reference camera's stays the identity: it fixes the gauge). Per frame:
// ref_T_sheet. A dot's residual is its projection minus its measured pixel, through OpenCV's lens
// model (geometry::PinholeCamera::project), under a Huber loss.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "papertrack/calibration/rig_calibration.hpp"

namespace papertrack::calibration::detail {

using IntrinsicBlock = std::array<double, 9>;  // fx fy cx cy k1 k2 p1 p2 k3
using PoseBlock = std::array<double, 6>;       // angle-axis, translation

struct BaDot {
  std::size_t camera = 0;
  std::size_t frame = 0;
  Eigen::Vector3d point_sheet_m = Eigen::Vector3d::Zero();
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();
  int marker_id = 0;
};

struct BaState {
  std::vector<IntrinsicBlock> intrinsics;  // per camera
  std::vector<PoseBlock> camera_T_ref;     // per camera
  std::vector<PoseBlock> ref_T_sheet;      // per frame
};

struct BaOptions {
  std::size_t reference_camera = 0;
  bool fix_intrinsics = false;
  FixedDistortion fixed_distortion;
  double huber_px = 1.0;
  int max_iterations = 200;
  bool covariance = false;
};

struct BaCovariance {
  std::vector<Eigen::Matrix<double, 9, 9>> intrinsics;  // per camera; zero when fixed
  std::vector<Eigen::Matrix<double, 6, 6>> camera_T_ref;
};

struct BaSummary {
  int iterations = 0;
  bool usable = false;
  std::string message;
  std::optional<BaCovariance> covariance;  // unscaled (J^T J)^-1 blocks
};

/// Adjusts `state` in place over `dots`. Frames without dots and cameras without dots are left
/// out of the problem.
BaSummary run_bundle_adjustment(const std::vector<BaDot>& dots, BaState& state,
                                const BaOptions& options);

/// The pixel of a sheet point with the given blocks (the residual's model, in doubles).
Eigen::Vector2d project_dot(const IntrinsicBlock& intrinsics, const PoseBlock& camera_T_ref,
                            const PoseBlock& ref_T_sheet, const Eigen::Vector3d& point_sheet_m);

}  // namespace papertrack::calibration::detail
