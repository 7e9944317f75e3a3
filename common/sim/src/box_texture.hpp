#pragma once
// A grey texture that answers "what is your mean over this axis-aligned box?" in constant time
// and exactly: a summed-area table of the texels, read with fractional box edges (the texture is
// piecewise constant, so its integral is bilinear between table entries). Used by the mesh
// renderer to box-filter a face image over each pixel's footprint.
//
// Texel (i, j) covers [i, i + 1) x [j, j + 1) in texel coordinates. The table holds uint32 sums;
// every sum the query forms is a sum over a rectangle of texels, so the modular arithmetic of
// unsigned integers gives it exactly while the texture's total stays below 2^32. A printed face
// is mostly flat (paper, the insides of bars): for each texel the table also keeps how far the
// texture stays equal to it, so that a box inside such a region costs one look-up.

#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace papertrack::sim::detail {

class BoxTexture {
 public:
  /// Most texels a table may have: 255 * texels must stay below 2^32.
  static constexpr std::int64_t kMaxTexels = 16'000'000;

  BoxTexture() = default;
  /// From a CV_8UC1 image. Throws std::invalid_argument for another type, an empty image or
  /// more than kMaxTexels texels.
  explicit BoxTexture(const cv::Mat& image);

  int width() const { return width_; }
  int height() const { return height_; }

  /// Mean grey (0..255) over [x0, x1] x [y0, y1], clipped to the texture. A box of (nearly) no
  /// area after clipping yields the texel under its centre (clamped into the texture).
  float box_mean(float x0, float y0, float x1, float y1) const;

 private:
  std::uint32_t at(int x, int y) const {
    return sums_[static_cast<std::size_t>(y) * stride_ + static_cast<std::size_t>(x)];
  }

  int width_ = 0;
  int height_ = 0;
  int stride_ = 0;                   // width + 1
  std::vector<std::uint32_t> sums_;  // (width + 1) x (height + 1): sums_[y][x] = sum of texels
                                     // [0, x) x [0, y)
  std::vector<std::uint8_t> texels_;
  // Per texel, its value (low byte) and its flat radius (high byte): the Chebyshev distance (at
  // most 255 texels) to the nearest texel with a differing 8-neighbour, within which every texel
  // has its value. In tiles of 8 x 8 (two cache lines), so that neighbouring pixels, which look
  // a few texels apart in any direction, mostly read the same lines.
  std::vector<std::uint16_t> flat_;
  int flat_tiles_x_ = 0;
  std::size_t flat_index(int x, int y) const {
    return ((static_cast<std::size_t>(y >> 3) * flat_tiles_x_ + static_cast<std::size_t>(x >> 3))
            << 6) +
           static_cast<std::size_t>(((y & 7) << 3) | (x & 7));
  }
};

// Inline: the renderer calls it for every pixel of the sheet.
inline float BoxTexture::box_mean(float x0, float y0, float x1, float y1) const {
  const float w = static_cast<float>(width_), h = static_cast<float>(height_);
  x0 = std::clamp(x0, 0.0f, w);
  x1 = std::clamp(x1, 0.0f, w);
  y0 = std::clamp(y0, 0.0f, h);
  y1 = std::clamp(y1, 0.0f, h);
  const float area = (x1 - x0) * (y1 - y0);
  if (!(area > 1e-6f)) {
    const int cx = std::min(static_cast<int>(0.5f * (x0 + x1)), width_ - 1);
    const int cy = std::min(static_cast<int>(0.5f * (y0 + y1)), height_ - 1);
    return texels_[static_cast<std::size_t>(cy) * width_ + cx];
  }
  // Box edges as texel index + fraction, the fraction in [0, 1] (1 only on the last texel).
  const int a0 = std::min(static_cast<int>(x0), width_ - 1);
  const int a1 = std::min(static_cast<int>(x1), width_ - 1);
  const int b0 = std::min(static_cast<int>(y0), height_ - 1);
  const int b1 = std::min(static_cast<int>(y1), height_ - 1);
  {
    // Inside a flat region: the mean is the texel's value.
    const int cx = (a0 + a1) / 2, cy = (b0 + b1) / 2;
    const std::uint16_t flat = flat_[flat_index(cx, cy)];
    if ((flat >> 8) >= std::max({cx - a0, a1 - cx, cy - b0, b1 - cy})) return flat & 0xFF;
  }
  const float f0 = x0 - static_cast<float>(a0), f1 = x1 - static_cast<float>(a1);
  const float g0 = y0 - static_cast<float>(b0), g1 = y1 - static_cast<float>(b1);
  // The integral over the box is, along each axis, the full texels [a0, a1) minus f0 of texel a0
  // plus f1 of texel a1; so it is a weighted sum of nine texel-rectangle sums, each exact in
  // integers. Rows: b0, b0 + 1, b1, b1 + 1.
  const int rows[4] = {b0, b0 + 1, b1, b1 + 1};
  std::uint32_t full[4], lo[4], hi[4];  // per row: S(a1) - S(a0), S(a0+1) - S(a0), S(a1+1) - S(a1)
  for (int k = 0; k < 4; ++k) {
    const std::uint32_t* r = sums_.data() + static_cast<std::size_t>(rows[k]) * stride_;
    full[k] = r[a1] - r[a0];
    lo[k] = r[a0 + 1] - r[a0];
    hi[k] = r[a1 + 1] - r[a1];
  }
  const auto rect = [](const std::uint32_t* d, int top, int bottom) {
    return static_cast<float>(d[bottom] - d[top]);  // rows [rows[top], rows[bottom])
  };
  const float wx[3] = {1.0f, -f0, f1};
  const std::uint32_t* d[3] = {full, lo, hi};
  float sum = 0.0f;
  for (int i = 0; i < 3; ++i)
    sum += wx[i] * (rect(d[i], 0, 2) - g0 * rect(d[i], 0, 1) + g1 * rect(d[i], 2, 3));
  return sum / area;
}

}  // namespace papertrack::sim::detail
