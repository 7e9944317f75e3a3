#pragma once
// A pinhole camera with OpenCV's five-parameter lens distortion (k1, k2, p1, p2, k3).
//
// Frames: the camera frame is OpenCV's (x right, y down, z forward along the optical axis); the
// world frame is the table's (plane z = 0, z up, metres). A camera's pose is `world_T_camera`,
// which maps camera coordinates to world coordinates: x_world = world_T_camera * x_camera.
// Pixels follow OpenCV: the centre of the top-left pixel is (0, 0), so the image covers
// [-0.5, width - 0.5] x [-0.5, height - 0.5].
//
// Projection is exactly cv::projectPoints: (x, y) = (X/Z, Y/Z), r^2 = x^2 + y^2,
//   x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2)
//   y_d = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y
//   u = fx x_d + skew y_d + cx,  v = fy y_d + cy.
// (OpenCV ignores the skew entry K(0,1); with skew = 0, which is what its calibration estimates,
// the two agree exactly.)

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "papertrack/geometry/pose.hpp"

namespace papertrack::geometry {

/// OpenCV's radial (k1, k2, k3) and tangential (p1, p2) coefficients, in that model's units
/// (normalised image coordinates). All zero is an ideal pinhole.
struct Distortion {
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;
  double k3 = 0.0;

  bool is_zero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
};

/// The intrinsic parameters of one camera: focal lengths and principal point in pixels, the
/// distortion, and the image size the calibration belongs to.
struct CameraIntrinsics {
  double fx = 0.0;    // px
  double fy = 0.0;    // px
  double cx = 0.0;    // px
  double cy = 0.0;    // px
  double skew = 0.0;  // px; K(0,1)
  Distortion distortion;
  int width_px = 0;
  int height_px = 0;

  /// K = [fx skew cx; 0 fy cy; 0 0 1].
  Eigen::Matrix3d camera_matrix() const;
  /// Horizontal field of view of the undistorted pinhole, across the full image width.
  double horizontal_fov_rad() const;
  double vertical_fov_rad() const;
};

/// A half-line in the world: origin + s * direction, s >= 0, with |direction| = 1.
struct Ray3 {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();

  Eigen::Vector3d at(double s) const { return origin + s * direction; }
};

/// One calibrated camera: a name, its intrinsics and its pose in the world.
///
/// Immutable value type; cheap to copy.
/// The exposure and depth of field of a camera: optional fields of a calibration file
/// (docs/rig.md). The defaults are a typical machine-vision camera for this rig: 10 ms exposure,
/// an f/2 lens on a sensor of 3.75 um pixels (1/3", 1280 x 960), focused on the table.
struct CameraOptics {
  double exposure_s = 0.010;      // >= 0; 0: an instant (no motion blur)
  double f_number = 2.0;          // > 0
  double pixel_pitch_um = 3.75;   // > 0: with fx, the focal length in mm
  double focus_distance_m = 0.0;  // >= 0; 0: where the optical axis meets the table (z = 0)
};

class PinholeCamera {
 public:
  /// Throws std::invalid_argument if `id` is empty, a parameter is not finite, fx or fy <= 0,
  /// the image size is not positive, world_T_camera's rotation is not a rotation, or
  /// frame_rate_hz is negative (0 means "not stated").
  PinholeCamera(std::string id, const CameraIntrinsics& intrinsics, const Pose3& world_T_camera,
                double frame_rate_hz = 0.0);

  const std::string& id() const { return id_; }
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  const Pose3& world_T_camera() const { return world_T_camera_; }
  const Pose3& camera_T_world() const { return camera_T_world_; }
  /// Nominal frame rate; 0 when the calibration does not say.
  double frame_rate_hz() const { return frame_rate_hz_; }
  /// Exposure and lens; the defaults when the calibration does not say (optics_stated()).
  const CameraOptics& optics() const { return optics_; }
  bool optics_stated() const { return optics_stated_; }
  /// Throws std::invalid_argument for a value out of CameraOptics' ranges.
  void set_optics(const CameraOptics& optics);
  /// Distance along the optical axis at which the lens is focused: focus_distance_m, or where
  /// the axis meets the table plane z = 0 (infinity when it does not).
  double focus_distance_m() const;
  /// Radius, in pixels, of the disc into which the lens spreads a point at camera depth depth_m
  /// (thin lens: aperture f / N, focal length fx x pixel pitch).
  double defocus_radius_px(double depth_m) const;
  int width_px() const { return intrinsics_.width_px; }
  int height_px() const { return intrinsics_.height_px; }
  /// Centre of projection in world coordinates.
  Eigen::Vector3d position_world() const { return world_T_camera_.translation(); }
  /// Unit optical axis (camera +z) in world coordinates.
  Eigen::Vector3d optical_axis_world() const { return world_T_camera_.linear().col(2); }

  /// Pixel of a world point, with distortion; nothing if the point is not in front of the camera
  /// (camera z <= 0). The pixel may lie outside the image.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& point_world) const;
  /// Pixel of a point given in camera coordinates; nothing if z <= 0.
  std::optional<Eigen::Vector2d> project_from_camera(const Eigen::Vector3d& point_camera) const;
  /// Pixel of an undistorted normalised image point (x, y) = (X/Z, Y/Z).
  Eigen::Vector2d distort_and_scale(const Eigen::Vector2d& normalized) const;

  /// Inverse of distort_and_scale: the undistorted normalised point (x, y) whose ray (x, y, 1)
  /// images to `pixel`. Newton's method to 1e-14 (1e-11 px); agrees with cv::undistortPoints
  /// to its own convergence (~1e-7 with its default 5 iterations, for moderate distortion).
  /// Meaningful for pixels inside the image of a camera whose distortion is invertible there.
  Eigen::Vector2d undistort(const Eigen::Vector2d& pixel) const;
  /// The world ray through the centre of `pixel`.
  Ray3 back_project(const Eigen::Vector2d& pixel) const;

  /// True when the pixel lies in the image, at least margin_px from its edges (edges at -0.5 and
  /// width - 0.5, height - 0.5).
  bool is_in_image(const Eigen::Vector2d& pixel, double margin_px = 0.0) const;
  /// True when the world point is in front of the camera, inside the part of the image plane where
  /// the radial distortion is one-to-one (beyond it, points far outside the field of view fold
  /// back into the image), and projects into the image with the margin.
  bool sees(const Eigen::Vector3d& point_world, double margin_px = 0.0) const;

  /// Largest undistorted radius r = |(x, y)| up to which the radial distortion r (1 + k1 r^2 +
  /// k2 r^4 + k3 r^6) still increases; infinity when it always does.
  double max_monotonic_radius() const { return max_monotonic_radius_; }

 private:
  std::string id_;
  CameraIntrinsics intrinsics_;
  Pose3 world_T_camera_;
  Pose3 camera_T_world_;
  double frame_rate_hz_ = 0.0;
  CameraOptics optics_;
  bool optics_stated_ = false;
  double max_monotonic_radius_ = 0.0;
};

/// Largest deviation max |(R^T R - I)_ij|; a rotation has ~1e-16.
double orthonormality_error(const Eigen::Matrix3d& rotation);
/// True when R is orthonormal to `tolerance` and det(R) > 0.
bool is_rotation(const Eigen::Matrix3d& rotation, double tolerance = 1e-6);

/// Rodrigues vector (axis * angle, as cv::Rodrigues) of a rotation, and back.
Eigen::Vector3d rodrigues_from_rotation(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d rotation_from_rodrigues(const Eigen::Vector3d& rodrigues);

/// world_T_camera of a camera at `position_world` whose optical axis points at `target_world`
/// and whose image "up" (camera -y) is as close as possible to `up_hint_world`. Throws
/// std::invalid_argument if the axis is (nearly) parallel to the hint or position == target.
Pose3 look_at(const Eigen::Vector3d& position_world, const Eigen::Vector3d& target_world,
              const Eigen::Vector3d& up_hint_world);

}  // namespace papertrack::geometry
