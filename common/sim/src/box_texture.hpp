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
  // Chebyshev distance (texels, at most 255) to the nearest texel with a differing 8-neighbour:
  // every texel within it has the same value.
  std::vector<std::uint8_t> flat_radius_;
};

}  // namespace papertrack::sim::detail
