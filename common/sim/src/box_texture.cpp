#include "box_texture.hpp"

#include <algorithm>
#include <stdexcept>

namespace papertrack::sim::detail {

BoxTexture::BoxTexture(const cv::Mat& image) {
  if (image.empty() || image.type() != CV_8UC1)
    throw std::invalid_argument("BoxTexture: the texture must be a non-empty CV_8UC1 image");
  if (static_cast<std::int64_t>(image.cols) * image.rows > kMaxTexels)
    throw std::invalid_argument("BoxTexture: more than 16 million texels (lower the dpi)");
  width_ = image.cols;
  height_ = image.rows;
  stride_ = width_ + 1;
  sums_.assign(static_cast<std::size_t>(stride_) * (height_ + 1), 0);
  texels_.resize(static_cast<std::size_t>(width_) * height_);
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* src = image.ptr<std::uint8_t>(y);
    std::copy(src, src + width_, texels_.begin() + static_cast<std::ptrdiff_t>(y) * width_);
    const std::uint32_t* above = sums_.data() + static_cast<std::size_t>(y) * stride_;
    std::uint32_t* row = sums_.data() + static_cast<std::size_t>(y + 1) * stride_;
    std::uint32_t run = 0;
    for (int x = 0; x < width_; ++x) {
      run += src[x];
      row[x + 1] = above[x + 1] + run;
    }
  }
  // Distance to the nearest edge texel: 0 on texels with a differing 8-neighbour, then a
  // forward and a backward pass of the unit-weight 8-neighbour chamfer (exact for Chebyshev).
  flat_radius_.assign(texels_.size(), 255);
  const auto texel = [&](int x, int y) {
    return texels_[static_cast<std::size_t>(y) * width_ + x];
  };
  const auto radius = [&](int x, int y) -> std::uint8_t& {
    return flat_radius_[static_cast<std::size_t>(y) * width_ + x];
  };
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx >= 0 && ny >= 0 && nx < width_ && ny < height_ && texel(nx, ny) != texel(x, y))
            radius(x, y) = 0;
        }
  const auto relax = [&](int x, int y, int nx, int ny) {
    if (nx < 0 || ny < 0 || nx >= width_ || ny >= height_) return;
    const int via = radius(nx, ny) + 1;
    if (via < radius(x, y)) radius(x, y) = static_cast<std::uint8_t>(via);
  };
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      relax(x, y, x - 1, y);
      relax(x, y, x - 1, y - 1);
      relax(x, y, x, y - 1);
      relax(x, y, x + 1, y - 1);
    }
  for (int y = height_ - 1; y >= 0; --y)
    for (int x = width_ - 1; x >= 0; --x) {
      relax(x, y, x + 1, y);
      relax(x, y, x + 1, y + 1);
      relax(x, y, x, y + 1);
      relax(x, y, x - 1, y + 1);
    }
}

float BoxTexture::box_mean(float x0, float y0, float x1, float y1) const {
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
    const std::size_t centre = static_cast<std::size_t>(cy) * width_ + cx;
    if (flat_radius_[centre] >= std::max({cx - a0, a1 - cx, cy - b0, b1 - cy}))
      return texels_[centre];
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
