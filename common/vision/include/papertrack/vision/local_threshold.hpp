#pragma once
// Local threshold by region mean (the paper's [18]): a pixel is light when
//   I(x, y) > mean of the (2r+1) x (2r+1) window around it + offset,
// with the window clipped at the image borders. The mean is exactly the integral-image region
// mean; it is computed with running column sums and a row prefix sum instead of a full integral
// image, so that the working set is two rows wide rather than the whole frame.
//
// One extension: inside a flat area wider than the window (the middle of a large marker's bar,
// a close-up) the local mean equals the pixel, and the rule above decides by noise. Where the
// neighbourhood holds no contrast (the 3 x 3 block means of 4 x 4 pixels around it span less than
// kFlatRange grey levels), the mean of a much wider window decides instead, with its own
// `flat_offset` (positive, so that flat areas with no contrast anywhere come out dark, not noise).
// Everywhere else, which is every pixel near an edge, the plain rule applies unchanged. The
// fallback needs r >= 14, so that the flatness neighbourhood (at most 7 px each way) stays within
// half the local window: a pixel whose local window only grazes an edge must count as flat.

#include <cstdint>
#include <vector>

#include "papertrack/vision/binary_image.hpp"
#include "papertrack/vision/image.hpp"

namespace papertrack::vision {

/// Largest supported window half-size: column sums of 2r+1 rows must fit 16 bits.
inline constexpr int kMaxThresholdRadius = 127;

/// Side of the blocks on which flatness and the wide window are computed, pixels.
inline constexpr int kFlatBlockPx = 4;
/// The flat-area window is at least this many times the local one.
inline constexpr int kWideFactor = 4;
/// Half size of the wide window: kWideFactor r, and at least a tenth of the image's larger side
/// (so that it spans the bar of a marker that fills the frame).
int wide_threshold_radius(int radius_px, int width, int height);
/// A local window whose block means span less than this (grey levels) is flat.
inline constexpr int kFlatRange = 24;

/// The window half-size used for an image when the caller asks for the automatic one (radius 0).
int auto_threshold_radius(int width, int height);

/// Reusable buffers of the threshold stage.
class LocalThreshold {
 public:
  /// Binarises `image` into `out` (resized): light where I > local mean + offset, or, where the
  /// window is flat, I > wide mean + flat_offset. radius_px in 1..kMaxThresholdRadius, offsets
  /// within +-255. When `decisive` is given, it receives the pixels whose grey level is more than
  /// `decisive_margin` away from their threshold: decisions no noise could have made.
  void apply(const GreyImageView& image, int radius_px, double offset, double flat_offset,
             BitImage& out, BitImage* decisive = nullptr, int decisive_margin = 24);
  std::size_t capacity_bytes() const;

 private:
  static constexpr int kBlock = kFlatBlockPx;
  void wide_levels(const GreyImageView& image, int r, double offset);

  std::vector<std::uint16_t> column_sums_;
  std::vector<std::uint32_t> prefix_;
  std::vector<float> inverse_count_x_;
  std::vector<std::int16_t> level_;
  BitImage scratch_decisive_;  // when the caller does not want them
  int blocks_x_ = 0;
  std::vector<std::uint64_t> cell_integral_;  // integral image over 16 x 16 px cells
  std::vector<std::uint32_t> cell_sums_;
  std::vector<std::int16_t> cell_row_;
  std::vector<std::uint32_t> row_block_sums_;  // one block row's sums
  std::vector<std::int16_t> wide_cell_level_;  // the wide window's level on a coarse grid
  std::vector<std::int16_t> block_mean_, range_max_, range_min_;
  std::vector<std::int16_t> wide_level_;  // per block: the wide window's level, or none
  std::vector<std::int16_t> wide_row_;    // the same, per pixel of the current row
};

}  // namespace papertrack::vision
