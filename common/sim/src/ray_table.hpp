#pragma once
// The undistorted ray through every pixel corner of one camera, so that the mesh renderer can
// ray-cast (capsules, sub-pixel samples) without inverting the lens distortion per pixel.

#include <vector>

#include "papertrack/geometry/camera.hpp"

namespace papertrack::sim::detail {

class RayTable {
 public:
  /// Normalised undistorted coordinates (x, y) of every pixel corner (u - 0.5, v - 0.5),
  /// u = 0..width, v = 0..height, as PinholeCamera::undistort gives them (a coarse lattice of
  /// its exact inversions, interpolated, then refined by Newton steps on distort_and_scale to
  /// 1e-5 px), stored as float (~4e-5 px).
  explicit RayTable(const geometry::PinholeCamera& camera);

  const geometry::CameraIntrinsics& intrinsics() const { return intrinsics_; }
  /// True when the table was built for these intrinsics (the rays do not depend on the pose).
  bool matches(const geometry::CameraIntrinsics& other) const;

  /// Normalised undistorted coordinates of the ray through image point (px, py) (OpenCV pixel
  /// coordinates): bilinear between the corners, clamped to the image.
  void ray(double px, double py, double& x, double& y) const {
    double gx = px + 0.5, gy = py + 0.5;
    gx = gx < 0 ? 0 : (gx > width_ ? width_ : gx);
    gy = gy < 0 ? 0 : (gy > height_ ? height_ : gy);
    int i = static_cast<int>(gx), j = static_cast<int>(gy);
    if (i >= width_) i = width_ - 1;
    if (j >= height_) j = height_ - 1;
    const double fx = gx - i, fy = gy - j;
    const float* c00 = corner(i, j);
    const float* c01 = corner(i, j + 1);
    x = (1 - fy) * ((1 - fx) * c00[0] + fx * c00[2]) + fy * ((1 - fx) * c01[0] + fx * c01[2]);
    y = (1 - fy) * ((1 - fx) * c00[1] + fx * c00[3]) + fy * ((1 - fx) * c01[1] + fx * c01[3]);
  }
  /// The ray through the centre of pixel (u, v): the mean of its four corners.
  void centre_ray(int u, int v, double& x, double& y) const {
    const float* c00 = corner(u, v);
    const float* c01 = corner(u, v + 1);
    x = 0.25 * (double(c00[0]) + c00[2] + c01[0] + c01[2]);
    y = 0.25 * (double(c00[1]) + c00[3] + c01[1] + c01[3]);
  }

 private:
  const float* corner(int i, int j) const {
    return xy_.data() + 2 * (static_cast<std::size_t>(j) * (width_ + 1) + i);
  }

  geometry::CameraIntrinsics intrinsics_;
  int width_ = 0;
  int height_ = 0;
  std::vector<float> xy_;  // (width + 1) x (height + 1) corners, (x, y) each
};

}  // namespace papertrack::sim::detail
