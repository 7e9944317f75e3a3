#include "papertrack/geometry/camera.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace papertrack::geometry {
namespace {

bool all_finite(const CameraIntrinsics& k) {
  const Distortion& d = k.distortion;
  for (double v : {k.fx, k.fy, k.cx, k.cy, k.skew, d.k1, d.k2, d.p1, d.p2, d.k3}) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// Smallest r > 0 where d/dr [r (1 + k1 r^2 + k2 r^4 + k3 r^6)] = 1 + 3 k1 u + 5 k2 u^2 + 7 k3 u^3
// (u = r^2) reaches zero; infinity if it stays positive up to r = 10 (84 degrees off axis, beyond
// any lens this model describes).
double monotonic_radius(const Distortion& d) {
  auto slope = [&](double u) { return 1 + u * (3 * d.k1 + u * (5 * d.k2 + u * 7 * d.k3)); };
  constexpr double kMaxU = 100.0;
  constexpr int kSteps = 4000;
  double u_prev = 0.0;
  for (int i = 1; i <= kSteps; ++i) {
    const double u = kMaxU * i / kSteps;
    if (slope(u) <= 0) {
      double lo = u_prev, hi = u;
      for (int it = 0; it < 60; ++it) {
        const double mid = (lo + hi) / 2;
        (slope(mid) > 0 ? lo : hi) = mid;
      }
      return std::sqrt(lo);
    }
    u_prev = u;
  }
  return std::numeric_limits<double>::infinity();
}

// The distortion map of normalised coordinates and its Jacobian.
Eigen::Vector2d distort(const Distortion& d, const Eigen::Vector2d& p, Eigen::Matrix2d* jacobian) {
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  const Eigen::Vector2d out(x * radial + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * x * x),
                            y * radial + d.p1 * (r2 + 2 * y * y) + 2 * d.p2 * x * y);
  if (jacobian != nullptr) {
    // d(radial)/dx = 2 x g with g = k1 + 2 k2 r^2 + 3 k3 r^4.
    const double g = d.k1 + r2 * (2 * d.k2 + r2 * 3 * d.k3);
    const double cross = 2 * g * x * y + 2 * d.p1 * x + 2 * d.p2 * y;
    (*jacobian)(0, 0) = radial + 2 * g * x * x + 2 * d.p1 * y + 6 * d.p2 * x;
    (*jacobian)(0, 1) = cross;
    (*jacobian)(1, 0) = cross;
    (*jacobian)(1, 1) = radial + 2 * g * y * y + 6 * d.p1 * y + 2 * d.p2 * x;
  }
  return out;
}

}  // namespace

Eigen::Matrix3d CameraIntrinsics::camera_matrix() const {
  Eigen::Matrix3d k;
  k << fx, skew, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

double CameraIntrinsics::horizontal_fov_rad() const {
  // Edges of the image are at -0.5 and width - 0.5.
  return std::atan((cx + 0.5) / fx) + std::atan((width_px - 0.5 - cx) / fx);
}

double CameraIntrinsics::vertical_fov_rad() const {
  return std::atan((cy + 0.5) / fy) + std::atan((height_px - 0.5 - cy) / fy);
}

PinholeCamera::PinholeCamera(std::string id, const CameraIntrinsics& intrinsics,
                             const Pose3& world_T_camera, double frame_rate_hz)
    : id_(std::move(id)),
      intrinsics_(intrinsics),
      world_T_camera_(world_T_camera),
      frame_rate_hz_(frame_rate_hz) {
  if (id_.empty()) throw std::invalid_argument("camera id is empty");
  const std::string where = "camera '" + id_ + "': ";
  if (!all_finite(intrinsics_)) throw std::invalid_argument(where + "intrinsics are not finite");
  if (!(intrinsics_.fx > 0) || !(intrinsics_.fy > 0)) {
    throw std::invalid_argument(where + "focal lengths must be > 0");
  }
  if (intrinsics_.width_px <= 0 || intrinsics_.height_px <= 0) {
    throw std::invalid_argument(where + "image size must be > 0");
  }
  if (!world_T_camera_.matrix().allFinite()) {
    throw std::invalid_argument(where + "pose is not finite");
  }
  if (!is_rotation(world_T_camera_.linear())) {
    throw std::invalid_argument(where + "pose rotation is not a rotation");
  }
  if (!std::isfinite(frame_rate_hz_) || frame_rate_hz_ < 0) {
    throw std::invalid_argument(where + "frame rate must be >= 0");
  }
  camera_T_world_ = world_T_camera_.inverse(Eigen::Isometry);
  max_monotonic_radius_ = monotonic_radius(intrinsics_.distortion);
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& point_world) const {
  return project_from_camera(camera_T_world_ * point_world);
}

std::optional<Eigen::Vector2d> PinholeCamera::project_from_camera(
    const Eigen::Vector3d& point_camera) const {
  if (!(point_camera.z() > 0)) return std::nullopt;
  return distort_and_scale(point_camera.head<2>() / point_camera.z());
}

Eigen::Vector2d PinholeCamera::distort_and_scale(const Eigen::Vector2d& normalized) const {
  const CameraIntrinsics& k = intrinsics_;
  const Eigen::Vector2d d = distort(k.distortion, normalized, nullptr);
  return {k.fx * d.x() + k.skew * d.y() + k.cx, k.fy * d.y() + k.cy};
}

Eigen::Vector2d PinholeCamera::undistort(const Eigen::Vector2d& pixel) const {
  const CameraIntrinsics& k = intrinsics_;
  const double yd = (pixel.y() - k.cy) / k.fy;
  const Eigen::Vector2d target((pixel.x() - k.cx - k.skew * yd) / k.fx, yd);
  if (k.distortion.is_zero()) return target;

  // Newton on distort(p) = target, started at the distorted point itself. Each step is kept only
  // while it reduces the residual, so the result never gets worse than the start. It stops at a
  // residual of 1e-14 (1e-11 px): chasing the last bits of rounding would cost every call dozens
  // of halved steps that cannot improve (this is the tracker's hot loop: every dot, every update).
  constexpr double kToleranceSquared = 1e-28;
  Eigen::Vector2d p = target;
  Eigen::Matrix2d jacobian;
  Eigen::Vector2d residual = distort(k.distortion, p, &jacobian) - target;
  for (int iteration = 0; iteration < 50 && residual.squaredNorm() > kToleranceSquared;
       ++iteration) {
    const double det = jacobian.determinant();
    if (!(std::abs(det) > 1e-12)) break;
    Eigen::Vector2d step = jacobian.inverse() * residual;
    Eigen::Matrix2d next_jacobian;
    Eigen::Vector2d next_residual;
    bool improved = false;
    for (int halving = 0; halving < 30; ++halving) {
      next_residual = distort(k.distortion, p - step, &next_jacobian) - target;
      if (next_residual.norm() < residual.norm()) {
        improved = true;
        break;
      }
      step /= 2;
    }
    if (!improved) break;
    p -= step;
    residual = next_residual;
    jacobian = next_jacobian;
  }
  return p;
}

Ray3 PinholeCamera::back_project(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d n = undistort(pixel);
  Ray3 ray;
  ray.origin = world_T_camera_.translation();
  ray.direction = (world_T_camera_.linear() * Eigen::Vector3d(n.x(), n.y(), 1.0)).normalized();
  return ray;
}

bool PinholeCamera::is_in_image(const Eigen::Vector2d& pixel, double margin_px) const {
  return pixel.x() >= -0.5 + margin_px && pixel.y() >= -0.5 + margin_px &&
         pixel.x() <= intrinsics_.width_px - 0.5 - margin_px &&
         pixel.y() <= intrinsics_.height_px - 0.5 - margin_px;
}

bool PinholeCamera::sees(const Eigen::Vector3d& point_world, double margin_px) const {
  const Eigen::Vector3d c = camera_T_world_ * point_world;
  if (!(c.z() > 0)) return false;
  const Eigen::Vector2d n = c.head<2>() / c.z();
  if (!(n.norm() < max_monotonic_radius_)) return false;
  return is_in_image(distort_and_scale(n), margin_px);
}

double orthonormality_error(const Eigen::Matrix3d& rotation) {
  return (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

bool is_rotation(const Eigen::Matrix3d& rotation, double tolerance) {
  return rotation.allFinite() && orthonormality_error(rotation) <= tolerance &&
         rotation.determinant() > 0;
}

Eigen::Vector3d rodrigues_from_rotation(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd aa(rotation);
  return aa.axis() * aa.angle();
}

Eigen::Matrix3d rotation_from_rodrigues(const Eigen::Vector3d& rodrigues) {
  const double angle = rodrigues.norm();
  if (angle == 0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rodrigues / angle).toRotationMatrix();
}

Pose3 look_at(const Eigen::Vector3d& position_world, const Eigen::Vector3d& target_world,
              const Eigen::Vector3d& up_hint_world) {
  const Eigen::Vector3d forward = target_world - position_world;
  if (!(forward.norm() > 1e-12)) throw std::invalid_argument("look_at: position == target");
  const Eigen::Vector3d z = forward.normalized();
  // Camera y points down in the image, so the image "up" is -y.
  const Eigen::Vector3d x = z.cross(up_hint_world);
  if (!(x.norm() > 1e-9)) throw std::invalid_argument("look_at: axis parallel to up hint");
  const Eigen::Vector3d x_unit = x.normalized();
  const Eigen::Vector3d y = z.cross(x_unit);
  Pose3 world_T_camera = Pose3::Identity();
  world_T_camera.linear().col(0) = x_unit;
  world_T_camera.linear().col(1) = y;
  world_T_camera.linear().col(2) = z;
  world_T_camera.translation() = position_world;
  return world_T_camera;
}

}  // namespace papertrack::geometry

namespace papertrack::geometry {

void PinholeCamera::set_optics(const CameraOptics& o) {
  if (!(o.exposure_s >= 0) || !std::isfinite(o.exposure_s))
    throw std::invalid_argument("exposure_s must be a finite number >= 0");
  if (!(o.f_number > 0) || !std::isfinite(o.f_number))
    throw std::invalid_argument("f_number must be a finite number > 0");
  if (!(o.pixel_pitch_um > 0) || !std::isfinite(o.pixel_pitch_um))
    throw std::invalid_argument("pixel_pitch_um must be a finite number > 0");
  if (!(o.focus_distance_m >= 0) || !std::isfinite(o.focus_distance_m))
    throw std::invalid_argument("focus_distance_m must be a finite number >= 0");
  optics_ = o;
  optics_stated_ = true;
}

double PinholeCamera::focus_distance_m() const {
  if (optics_.focus_distance_m > 0) return optics_.focus_distance_m;
  const double axis_z = optical_axis_world().z();
  if (!(axis_z < -1e-9)) return std::numeric_limits<double>::infinity();
  return std::max(0.0, position_world().z()) / -axis_z;
}

double PinholeCamera::defocus_radius_px(double depth_m) const {
  const double f_m = intrinsics_.fx * optics_.pixel_pitch_um * 1e-6;
  const double s = focus_distance_m();
  if (!(depth_m > f_m) || !(s > f_m)) return 0.0;
  // Blur circle on the sensor: c = A |d - s| / d * f / (s - f), A = f / N; in pixels / pitch.
  const double aperture_m = f_m / optics_.f_number;
  const double inv_s = std::isinf(s) ? 0.0 : 1.0 / s;
  const double c_m = aperture_m * f_m * std::abs(inv_s - 1.0 / depth_m) /
                     (std::isinf(s) ? 1.0 : (1.0 - f_m * inv_s));
  return 0.5 * c_m / (optics_.pixel_pitch_um * 1e-6);
}

}  // namespace papertrack::geometry
