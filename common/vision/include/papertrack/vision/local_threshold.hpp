#pragma once
// Local threshold by region mean (the paper's [18]): a pixel is light when
//   I(x, y) > mean of the (2r+1) x (2r+1) window around it + offset,
// with the window clipped at the image borders. The mean is exactly the integral-image region
// mean; it is computed with running column sums and a row prefix sum instead of a full integral
// image, so that the working set is two rows wide rather than the whole frame.
//
// One extension: inside a flat area wider than the window (the middle of a large marker's bar,
// a close-up) the local mean equals the pixel, and the rule above decides by noise. Where the
// neighbourhood holds no contrast (the 3 x 3 block means of 8 x 8 pixels around it span less than
// kFlatRange grey levels), the mean of a window kWideFactor times wider decides instead.
// Everywhere else, which is every pixel near an edge, the plain rule applies unchanged. The
// fallback needs r >= 15 (one block either side inside the window).

#include <cstdint>
#include <vector>

#include "papertrack/vision/binary_image.hpp"
#include "papertrack/vision/image.hpp"

namespace papertrack::vision {

/// Largest supported window half-size: column sums of 2r+1 rows must fit 16 bits.
inline constexpr int kMaxThresholdRadius = 127;

/// The flat-area window is this many times the local one.
inline constexpr int kWideFactor = 4;
/// A local window whose block means span less than this (grey levels) is flat.
inline constexpr int kFlatRange = 24;

/// The window half-size used for an image when the caller asks for the automatic one (radius 0).
int auto_threshold_radius(int width, int height);

/// Reusable buffers of the threshold stage.
class LocalThreshold {
 public:
  /// Binarises `image` into `out` (resized). radius_px in 1..kMaxThresholdRadius. When
  /// `decisive` is given, it receives the pixels whose grey level is more than
  /// `decisive_margin` away from their threshold: decisions no noise could have made.
  void apply(const GreyImageView& image, int radius_px, double offset, BitImage& out,
             BitImage* decisive = nullptr, int decisive_margin = 24);
  std::size_t capacity_bytes() const;

 private:
  static constexpr int kBlock = 8;
  void wide_levels(const GreyImageView& image, int r, double offset);

  std::vector<std::uint16_t> column_sums_;
  std::vector<std::uint32_t> prefix_;
  std::vector<float> inverse_count_x_;
  std::vector<std::int16_t> level_;
  BitImage scratch_decisive_;  // when the caller does not want them
  int blocks_x_ = 0;
  std::vector<std::uint64_t> block_sums_;  // integral image over 8 x 8 blocks
  std::vector<std::uint16_t> column_block_;  // one block row's column sums
  std::vector<std::int16_t> block_mean_, range_max_, range_min_;
  std::vector<std::int16_t> wide_level_;  // per block: the wide window's level, or none
  std::vector<std::int16_t> wide_row_;    // the same, per pixel of the current row
};

}  // namespace papertrack::vision
