#pragma once
// Adaptive supersampling of any point-sampled scene: the general renderer for scenes that are not
// polygons in the image (a bent sheet, several surfaces), where each sample asks "what does the
// camera see through this point?".
//
// Every pixel corner is shaded first; a pixel whose four corners agree, and whose eight
// neighbours' corners agree too, is taken as uniform. The others (edge pixels and a one-pixel
// margin around them, which catches corners of shapes that poke into a pixel between its corner
// samples) average an n x n stratified grid of jittered samples. The jitter comes from a hash of
// pixel and seed, so the image is deterministic and independent of evaluation order. Features
// narrower than about a pixel may be missed altogether.
//
// Point sampling leaves noise of about 1 / (2 n) of a pixel's coverage on edge pixels; use
// CoverageRaster where the scene is polygons and the ground truth must be exact.

#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "papertrack/markers/marker_geometry.hpp"
#include "papertrack/sim/hash.hpp"

namespace papertrack::sim {

struct SupersampleOptions {
  int samples_per_axis = 4;  // n: n x n samples per non-uniform pixel
  std::uint32_t seed = 1;
};

namespace detail {
inline double unit_interval(std::uint32_t bits) {
  return (bits >> 8) * (1.0 / 16777216.0);
}
}  // namespace detail

/// Renders a CV_32FC1 image of `size` where pixel (x, y) is the mean of `shade(Point2)` over the
/// pixel's square [x - 0.5, x + 0.5) x [y - 0.5, y + 0.5) (OpenCV pixel-centre convention).
template <class Shade>
cv::Mat render_supersampled(cv::Size size, Shade&& shade, const SupersampleOptions& options) {
  using markers::Point2;
  if (size.width <= 0 || size.height <= 0)
    throw std::invalid_argument("render_supersampled: image size must be positive");
  if (options.samples_per_axis < 1 || options.samples_per_axis > 64)
    throw std::invalid_argument("render_supersampled: samples_per_axis must be in 1..64");
  const int w = size.width, h = size.height, lattice_w = w + 1;
  std::vector<float> corners(static_cast<std::size_t>(lattice_w) * (h + 1));
  for (int j = 0; j <= h; ++j)
    for (int i = 0; i <= w; ++i)
      corners[static_cast<std::size_t>(j) * lattice_w + i] =
          static_cast<float>(shade(Point2{i - 0.5, j - 0.5}));

  cv::Mat mixed(size, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const float* top = corners.data() + static_cast<std::size_t>(y) * lattice_w;
    const float* bottom = top + lattice_w;
    std::uint8_t* m = mixed.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x)
      m[x] = (top[x] != top[x + 1] || top[x] != bottom[x] || top[x] != bottom[x + 1]) ? 1 : 0;
  }
  cv::dilate(mixed, mixed, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));

  const int n = options.samples_per_axis;
  const double stratum = 1.0 / n, inv_count = 1.0 / (n * n);
  cv::Mat out(size, CV_32FC1);
  for (int y = 0; y < h; ++y) {
    const float* top = corners.data() + static_cast<std::size_t>(y) * lattice_w;
    const std::uint8_t* m = mixed.ptr<std::uint8_t>(y);
    float* dst = out.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      if (!m[x]) {
        dst[x] = top[x];
        continue;
      }
      std::uint32_t state = detail::mix32(detail::mix32(options.seed ^ 0x9e3779b9U) ^
                                          static_cast<std::uint32_t>(x) * 0x85ebca6bU ^
                                          static_cast<std::uint32_t>(y) * 0xc2b2ae35U);
      double sum = 0;
      for (int sy = 0; sy < n; ++sy)
        for (int sx = 0; sx < n; ++sx) {
          state = detail::mix32(state + 0x6d2b79f5U);
          const double jx = detail::unit_interval(state);
          state = detail::mix32(state + 0x6d2b79f5U);
          const double jy = detail::unit_interval(state);
          sum += shade(Point2{x - 0.5 + (sx + jx) * stratum, y - 0.5 + (sy + jy) * stratum});
        }
      dst[x] = static_cast<float>(sum * inv_count);
    }
  }
  return out;
}

}  // namespace papertrack::sim
