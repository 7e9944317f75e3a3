#pragma once
// Linear motion blur of a small grey image (a marker's box): measured from the image's own
// spectrum and undone by a Wiener filter. A straight motion of L px averages the image over a
// box of length L along the motion, whose spectrum sinc(pi L f.d) is zero on every frequency f
// with f.d = 1 / L (d the motion's unit direction): summed over the lines perpendicular to d,
// the power spectrum shows a deep notch at 1 / L in that direction and in no other.

#include <opencv2/core/mat.hpp>
#include <optional>

#include "papertrack/vision/image.hpp"

namespace papertrack::vision {

/// A straight motion during the exposure, centred on the exposure's middle: the image is the
/// sharp one averaged over the segment from -0.5 (dx, dy) to +0.5 (dx, dy).
struct LinearBlur {
  double dx_px = 0, dy_px = 0;
  double length_px() const;
};

/// What estimate_linear_blur() accepts.
struct BlurSearch {
  double min_length_px = 3.0;  // shorter blurs are left to the thresholds
  double max_length_px = 12.0;
  /// How far (natural log of power) the notch must lie below the spectrum on both sides of it:
  /// a sharp image's spectrum has no notch that deep in any direction.
  double min_notch_depth = 1.5;
};

/// The blur of `image` (a few marker units of content at least, 24 px or more a side), or none
/// where its spectrum shows no notch of a linear blur within the search's lengths.
std::optional<LinearBlur> estimate_linear_blur(const GreyImageView& image,
                                               const BlurSearch& search = {});

/// Reusable buffers of deblur(): one call's spectra, kept between calls.
struct DeblurBuffers {
  cv::Mat padded, spectrum, restored;
};

/// `out` (8-bit, the size of `image`) = `image` deconvolved with the box of `blur` by a Wiener
/// filter, H / (H^2 + noise_to_signal) with H the box's (real, zero-phase) transfer function, so
/// that a symmetric blur is undone without moving anything. The image is extended by its edge
/// pixels beyond its borders. `out` may not alias `image`.
void deblur(const GreyImageView& image, const LinearBlur& blur, double noise_to_signal,
            DeblurBuffers& buffers, cv::Mat& out);

}  // namespace papertrack::vision
