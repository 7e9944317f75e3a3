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
  std::vector<std::uint8_t> flat_radius(texels_.size(), 255);
  const auto texel = [&](int x, int y) {
    return texels_[static_cast<std::size_t>(y) * width_ + x];
  };
  const auto radius = [&](int x, int y) -> std::uint8_t& {
    return flat_radius[static_cast<std::size_t>(y) * width_ + x];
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
  flat_tiles_x_ = (width_ + 7) / 8;
  flat_.assign(static_cast<std::size_t>(flat_tiles_x_) * ((height_ + 7) / 8) * 64, 0);
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x)
      flat_[flat_index(x, y)] = static_cast<std::uint16_t>(texel(x, y) | (radius(x, y) << 8));
}

}  // namespace papertrack::sim::detail
