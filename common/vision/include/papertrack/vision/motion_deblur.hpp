#pragma once
// Linear motion blur of a small grey image (a marker's box): measured from the image's own
// spectrum and undone by a Wiener filter. A straight motion of L px averages the image over a
// box of length L along the motion, whose spectrum sinc(pi L f.d) is zero on every frequency f
// with f.d = 1 / L (d the motion's unit direction): summed over the lines perpendicular to d,
// the power spectrum shows a notch at 1 / L in that direction.

#include <array>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

#include "papertrack/vision/image.hpp"

namespace papertrack::vision {

/// A straight motion during the exposure, centred on the exposure's middle: the image is the
/// sharp one averaged over the segment from -0.5 (dx, dy) to +0.5 (dx, dy).
struct LinearBlur {
  double dx_px = 0, dy_px = 0;
  double length_px() const;
};

/// Directions of the blur search over half a turn (a blur and its reverse are the same box).
inline constexpr int kBlurDirections = 36;

/// What MotionDeblur::estimate() accepts.
struct BlurSearch {
  /// Shorter blurs are left to the thresholds, which read every marker at 3 px
  /// (docs/accuracy.md); searching them too finds more false notches in sharp frames.
  double min_length_px = 4.0;
  double max_length_px = 12.0;
  /// How far (natural log of power) the notch must lie below the spectrum on both sides of it.
  /// Not a proof of blur: a marker's own comb of bars and dots notches a sharp image's spectrum
  /// about as deeply now and then. A wrong estimate costs a deconvolution and a read, not a
  /// marker: the detector's checks judge what the deblurred box shows.
  double min_notch_depth = 1.5;
};

/// Measures and undoes linear motion blur; owns its working memory, so that after the first box
/// of a given size it does not allocate. Not thread-safe.
class MotionDeblur {
 public:
  /// The blur of `image` (24 px or more a side, a few marker units of content), or none where
  /// its spectrum shows no notch of a linear blur within the search's lengths.
  std::optional<LinearBlur> estimate(const GreyImageView& image, const BlurSearch& search = {});

  /// `out` (8-bit, the size of `image`) = `image` deconvolved with the box of `blur` by a Wiener
  /// filter, H / (H^2 + noise_to_signal) with H the box's (real, zero-phase) transfer function,
  /// so that a symmetric blur is undone without moving anything. The image is extended by its
  /// edge pixels beyond its borders.
  void deblur(const GreyImageView& image, const LinearBlur& blur, double noise_to_signal,
              cv::Mat& out);

  std::size_t capacity_bytes() const;

 private:
  // Stages of estimate(): the windowed image's power spectrum into power_, then its mean per
  // bin of the frequency's component along each direction into profile_.
  void windowed_power(const GreyImageView& image);
  void directional_profiles(int bins, const std::array<bool, kBlurDirections>& searched);

  // Memory that grows to the largest box seen and never shrinks; a matrix of any smaller size is
  // a view of it, so that boxes of changing sizes (every frame of a live feed) do not allocate.
  struct Storage {
    std::vector<unsigned char> bytes;
    cv::Mat matrix(int rows, int cols, int type);
  };
  Storage windowed_, power_spectrum_, extended_, padded_, spectrum_, restored_;
  std::vector<float> hann_x_, hann_y_, power_, fx_, fy_, gain_;
  std::vector<double> profile_;
  std::vector<int> count_;
};

}  // namespace papertrack::vision
