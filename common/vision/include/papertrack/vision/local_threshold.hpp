#pragma once
// Local threshold by region mean (the paper's [18]): a pixel is light when
//   I(x, y) > mean of the (2r+1) x (2r+1) window around it + offset,
// with the window clipped at the image borders. The mean is exactly the integral-image region
// mean; it is computed with running column sums and a row prefix sum instead of a full integral
// image, so that the working set is two rows wide rather than the whole frame.

#include <cstdint>
#include <vector>

#include "papertrack/vision/binary_image.hpp"
#include "papertrack/vision/image.hpp"

namespace papertrack::vision {

/// Largest supported window half-size: column sums of 2r+1 rows must fit 16 bits.
inline constexpr int kMaxThresholdRadius = 127;

/// The window half-size used for an image when the caller asks for the automatic one (radius 0).
int auto_threshold_radius(int width, int height);

/// Reusable buffers of the threshold stage.
class LocalThreshold {
 public:
  /// Binarises `image` into `out` (resized). radius_px in 1..kMaxThresholdRadius.
  void apply(const GreyImageView& image, int radius_px, double offset, BitImage& out);
  std::size_t capacity_bytes() const;

 private:
  std::vector<std::uint16_t> column_sums_;
  std::vector<std::uint32_t> prefix_;
  std::vector<float> inverse_count_x_;
  std::vector<std::int16_t> level_;
};

}  // namespace papertrack::vision
