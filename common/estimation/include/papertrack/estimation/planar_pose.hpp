#pragma once
// Single-view pose of a planar marker (the paper's section IV-B, its reference [22]): the
// homography from the marker's plane to the undistorted image, decomposed in closed form, then
// refined on the reprojection error through the lens distortion with a robust (Huber) loss.
//
// Two decompositions are offered. The paper's (columns of H normalised, r3 = r1 x r2, nearest
// rotation) leans on H's projective terms, which for a 4 cm marker 0.9 m away are mostly noise:
// with 0.2 px of pixel noise it is off by tens of millimetres and degrees (docs/estimation.md).
// The default instead decomposes H's first-order behaviour at the dots' centroid, which the dots
// determine well, into the two poses a small plane always admits (it is seen tilted one way or
// the mirror way; Collins and Bartoli's "infinitesimal plane-based pose", IPPE), refines both and
// keeps the one with the lower error.
//
// Markers whose dots all lie on one line (codes with a single non-empty bar, such as (0,0,0,3))
// are refused: their pose has a free rotation about that line. The bar centres would fix it, but
// a bar's region centroid is not the image of its rectangle's centre under perspective and is
// shifted by the holes of its dots, so it is no model point; the standard sheet uses no such
// codes (markers::valid_codes_by_preference puts codes with a dot in every bar first).

#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>
#include <string_view>

#include "papertrack/estimation/observation.hpp"
#include "papertrack/geometry/camera.hpp"

namespace papertrack::estimation {

/// How a pose is refined on the reprojection error.
enum class RefineMethod {
  kNone,         // keep the closed-form (or absolute-orientation) pose
  kGaussNewton,  // our own Levenberg-Marquardt on the 6 pose parameters, Huber by reweighting
  kCeres,        // Ceres Solver, automatic derivatives, ceres::HuberLoss
};
std::string_view to_string(RefineMethod method);

struct RefineOptions {
  RefineMethod method = RefineMethod::kGaussNewton;
  /// Scale of the Huber loss on a dot's reprojection error, pixels: dots further off than this
  /// count linearly, not quadratically. <= 0 turns the robust loss off.
  double huber_px = 1.0;
  int max_iterations = 10;
};

/// Why a pose was not estimated.
enum class PoseStatus {
  kOk,
  kTooFewDots,     // fewer than PlanarPoseOptions::min_dots usable dots
  kCollinearDots,  // the dots lie (nearly) on one line, or all but one of them do
  kDegenerate,     // no usable homography (e.g. the marker seen edge-on)
  kPoorFit,        // the best pose leaves an RMS error above max_residual_rms_px
};
std::string_view to_string(PoseStatus status);

/// Which closed form starts the refinement.
enum class ClosedForm {
  kPlanarJacobian,     // both poses of the homography's Jacobian at the dots' centroid (default)
  kHomographyColumns,  // the paper's: columns of H normalised, r3 = r1 x r2, nearest rotation
};
std::string_view to_string(ClosedForm closed_form);

struct PlanarPoseOptions {
  ClosedForm closed_form = ClosedForm::kPlanarJacobian;
  RefineOptions refine;
  int min_dots = 4;
  /// Dots whose RMS distance from their best-fitting line is below this are collinear.
  double min_dot_spread_mm = 1.0;
  /// A pose whose RMS reprojection error over the dots is above this is refused: the dots are
  /// not the image of this marker's plane (wrong identities, a marker across a fold).
  double max_residual_rms_px = 3.0;
};

/// A marker's pose from one view.
struct ViewPose {
  PoseStatus status = PoseStatus::kDegenerate;
  /// Marker frame (observation.hpp) to world. Valid when status is kOk.
  geometry::Pose3 world_T_marker = geometry::Pose3::Identity();
  /// RMS reprojection error of the pose over the observation's dots, pixels.
  double residual_rms_px = 0.0;
  int dot_count = 0;

  bool ok() const { return status == PoseStatus::kOk; }
};

/// The direct linear transform: the homography H with image_i ~ H (plane_i, 1), from >= 4
/// correspondences, with Hartley's normalisation of both point sets. H(2,2) is fixed to 1 in the
/// normalised frames, which is safe whenever the centroid of the plane points is not imaged at
/// infinity. Nothing when the sizes differ, there are fewer than 4 points, or the system is
/// singular (e.g. collinear points).
std::optional<Eigen::Matrix3d> fit_homography(std::span<const Eigen::Vector2d> plane,
                                              std::span<const Eigen::Vector2d> image);

/// camera_T_plane from a homography that maps plane points (metres, z = 0) to undistorted
/// normalised image points (x, y) = (X/Z, Y/Z): r1, r2 from its first two columns normalised,
/// r3 = r1 x r2, the nearest rotation by SVD, t from the third column over the mean norm of the
/// first two, the sign chosen so that the plane's origin is in front of the camera. Nothing when
/// the columns are degenerate.
std::optional<geometry::Pose3> pose_from_homography(const Eigen::Matrix3d& homography);

/// The two camera_T_plane poses that agree with the homography (plane metres, z = 0 -> undistorted
/// normalised image) to first order at `plane_point`: the point's image and the Jacobian J of the
/// map there fix the depth of the point and the rotation up to the sign of the plane's tilt
/// along the line of sight. With the ray through the point's image rotated onto the optical axis
/// (rotation Rv), J = A Q / z where A is the projection's Jacobian in that frame and Q the plane's
/// first two rotated axes; B = A^-1 J then gives 1/z as its largest singular value and the third
/// row of Q from Q^T Q = I, up to sign. Nothing when the homography is degenerate there.
std::optional<std::array<geometry::Pose3, 2>> poses_from_homography_jacobian(
    const Eigen::Matrix3d& homography, const Eigen::Vector2d& plane_point);

/// RMS distance of points from their best-fitting line (total least squares), in their units.
double line_fit_rms(std::span<const Eigen::Vector2d> points);

/// True when the points fix a homography: at least four, and neither all of them nor all but
/// one lie within `min_spread` (RMS) of a line (with three on a line, four points do not).
bool supports_homography(std::span<const Eigen::Vector2d> points, double min_spread);

/// The single-view pipeline: undistort the dots, fit the homography, decompose, refine.
/// Dots with non-finite pixels are ignored.
ViewPose estimate_view_pose(const geometry::PinholeCamera& camera,
                            const MarkerObservation& observation,
                            const PlanarPoseOptions& options = {});

}  // namespace papertrack::estimation
