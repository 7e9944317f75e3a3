#pragma once
// Internal: a camera reduced to what the inner loops need, and projection through OpenCV's lens
// model with its Jacobian (the same formulas as geometry::PinholeCamera::project).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "papertrack/geometry/camera.hpp"

namespace papertrack::estimation::detail {

struct CameraModel {
  Eigen::Matrix3d R_cw = Eigen::Matrix3d::Identity();  // camera_T_world rotation
  Eigen::Vector3d t_cw = Eigen::Vector3d::Zero();
  double fx = 1, fy = 1, cx = 0, cy = 0, skew = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;

  static CameraModel of(const geometry::PinholeCamera& camera) {
    CameraModel m;
    m.R_cw = camera.camera_T_world().linear();
    m.t_cw = camera.camera_T_world().translation();
    const geometry::CameraIntrinsics& k = camera.intrinsics();
    m.fx = k.fx, m.fy = k.fy, m.cx = k.cx, m.cy = k.cy, m.skew = k.skew;
    m.k1 = k.distortion.k1, m.k2 = k.distortion.k2, m.p1 = k.distortion.p1;
    m.p2 = k.distortion.p2, m.k3 = k.distortion.k3;
    return m;
  }

  /// Pixel of a camera-frame point with z > 0; with `jacobian`, d pixel / d point.
  Eigen::Vector2d project_camera(const Eigen::Vector3d& pc,
                                 Eigen::Matrix<double, 2, 3>* jacobian = nullptr) const {
    const double iz = 1.0 / pc.z();
    const double x = pc.x() * iz, y = pc.y() * iz;
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    if (jacobian != nullptr) {
      const double g = k1 + r2 * (2 * k2 + r2 * 3 * k3);
      const double cross = 2 * g * x * y + 2 * p1 * x + 2 * p2 * y;
      const double dxx = radial + 2 * g * x * x + 2 * p1 * y + 6 * p2 * x;
      const double dyy = radial + 2 * g * y * y + 6 * p1 * y + 2 * p2 * x;
      // d pixel / d (x, y): [fx skew; 0 fy] * distortion Jacobian.
      const double a00 = fx * dxx + skew * cross, a01 = fx * cross + skew * dyy;
      const double a10 = fy * cross, a11 = fy * dyy;
      // d (x, y) / d point = [iz 0 -x iz; 0 iz -y iz].
      (*jacobian) << a00 * iz, a01 * iz, -(a00 * x + a01 * y) * iz, a10 * iz, a11 * iz,
          -(a10 * x + a11 * y) * iz;
    }
    return {fx * xd + skew * yd + cx, fy * yd + cy};
  }

  /// The undistorted normalised point (X/Z, Y/Z) of a pixel by Newton's method from the
  /// distorted point, which for lenses like the default rig's converges in 3-4 steps. False when
  /// it has not converged after a few steps (PinholeCamera::undistort, with its safeguards, is
  /// the fallback).
  bool undistort(const Eigen::Vector2d& pixel, Eigen::Vector2d& normalised) const {
    const double yd = (pixel.y() - cy) / fy;
    const double xd = (pixel.x() - cx - skew * yd) / fx;
    double x = xd, y = yd;
    if (k1 == 0 && k2 == 0 && k3 == 0 && p1 == 0 && p2 == 0) {
      normalised = {x, y};
      return true;
    }
    for (int iteration = 0; iteration < 8; ++iteration) {
      const double r2 = x * x + y * y;
      const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
      const double ex = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x) - xd;
      const double ey = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y - yd;
      if (ex * ex + ey * ey < 1e-26) {  // 1e-13 in normalised units: 1e-10 px
        normalised = {x, y};
        return true;
      }
      const double g = k1 + r2 * (2 * k2 + r2 * 3 * k3);
      const double cross = 2 * g * x * y + 2 * p1 * x + 2 * p2 * y;
      const double dxx = radial + 2 * g * x * x + 2 * p1 * y + 6 * p2 * x;
      const double dyy = radial + 2 * g * y * y + 6 * p1 * y + 2 * p2 * x;
      const double det = dxx * dyy - cross * cross;
      if (!(std::abs(det) > 1e-12)) return false;
      x -= (dyy * ex - cross * ey) / det;
      y -= (dxx * ey - cross * ex) / det;
    }
    return false;
  }

  Eigen::Vector3d to_camera(const Eigen::Vector3d& pw) const { return R_cw * pw + t_cw; }
};

}  // namespace papertrack::estimation::detail
