#include "ray_table.hpp"

#include <algorithm>
#include <cmath>

namespace papertrack::sim::detail {

RayTable::RayTable(const geometry::PinholeCamera& camera)
    : intrinsics_(camera.intrinsics()), width_(camera.width_px()), height_(camera.height_px()) {
  const auto& k = intrinsics_;
  const int cw = width_ + 1, ch = height_ + 1;
  xy_.resize(2 * static_cast<std::size_t>(cw) * ch);
  const auto store = [&](int i, int j, double x, double y) {
    float* c = xy_.data() + 2 * (static_cast<std::size_t>(j) * cw + i);
    c[0] = static_cast<float>(x);
    c[1] = static_cast<float>(y);
  };
  if (k.distortion.is_zero()) {
    for (int j = 0; j < ch; ++j) {
      const double y = (j - 0.5 - k.cy) / k.fy;
      for (int i = 0; i < cw; ++i)
        store(i, j, (i - 0.5 - k.cx - k.skew * y) / k.fx, y);
    }
    return;
  }
  // Exact inversions on a lattice every kStep corners (and on the last row and column).
  constexpr int kStep = 8;
  const int lw = (cw - 1 + kStep - 1) / kStep + 1, lh = (ch - 1 + kStep - 1) / kStep + 1;
  const auto lattice_u = [&](int a) { return std::min(a * kStep, cw - 1); };
  const auto lattice_v = [&](int b) { return std::min(b * kStep, ch - 1); };
  std::vector<Eigen::Vector2d> lattice(static_cast<std::size_t>(lw) * lh);
  for (int b = 0; b < lh; ++b)
    for (int a = 0; a < lw; ++a)
      lattice[static_cast<std::size_t>(b) * lw + a] =
          camera.undistort({lattice_u(a) - 0.5, lattice_v(b) - 0.5});
  for (int b = 0; b + 1 < lh; ++b) {
    const int v0 = lattice_v(b), v1 = lattice_v(b + 1);
    for (int a = 0; a + 1 < lw; ++a) {
      const int u0 = lattice_u(a), u1 = lattice_u(a + 1);
      const Eigen::Vector2d& p00 = lattice[static_cast<std::size_t>(b) * lw + a];
      const Eigen::Vector2d& p10 = lattice[static_cast<std::size_t>(b) * lw + a + 1];
      const Eigen::Vector2d& p01 = lattice[static_cast<std::size_t>(b + 1) * lw + a];
      const Eigen::Vector2d& p11 = lattice[static_cast<std::size_t>(b + 1) * lw + a + 1];
      // The inverse Jacobian d(x, y) / d(u, v) of this cell, for the Newton steps.
      Eigen::Matrix2d inverse_jacobian;
      inverse_jacobian.col(0) = 0.5 * ((p10 - p00) + (p11 - p01)) / (u1 - u0);
      inverse_jacobian.col(1) = 0.5 * ((p01 - p00) + (p11 - p10)) / (v1 - v0);
      const int v_end = b + 2 == lh ? v1 : v1 - 1, u_end = a + 2 == lw ? u1 : u1 - 1;
      for (int v = v0; v <= v_end; ++v) {
        const double ty = double(v - v0) / (v1 - v0);
        for (int u = u0; u <= u_end; ++u) {
          const double tx = double(u - u0) / (u1 - u0);
          Eigen::Vector2d x =
              (1 - ty) * ((1 - tx) * p00 + tx * p10) + ty * ((1 - tx) * p01 + tx * p11);
          const Eigen::Vector2d pixel(u - 0.5, v - 0.5);
          // Until the pixel is met to 1e-5 px (the float it is stored in holds ~4e-5 px).
          for (int iteration = 0; iteration < 4; ++iteration) {
            const Eigen::Vector2d residual = camera.distort_and_scale(x) - pixel;
            if (residual.squaredNorm() < 1e-10) break;
            x -= inverse_jacobian * residual;
          }
          store(u, v, x.x(), x.y());
        }
      }
    }
  }
}

bool RayTable::matches(const geometry::CameraIntrinsics& o) const {
  const auto& k = intrinsics_;
  return k.fx == o.fx && k.fy == o.fy && k.cx == o.cx && k.cy == o.cy && k.skew == o.skew &&
         k.width_px == o.width_px && k.height_px == o.height_px &&
         k.distortion.k1 == o.distortion.k1 && k.distortion.k2 == o.distortion.k2 &&
         k.distortion.p1 == o.distortion.p1 && k.distortion.p2 == o.distortion.p2 &&
         k.distortion.k3 == o.distortion.k3;
}

}  // namespace papertrack::sim::detail
