#include "papertrack/vision/motion_deblur.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>

namespace papertrack::vision {
namespace {

constexpr double kPi = std::numbers::pi;

// The box's transfer function at a frequency whose component along the motion is s (cycles per
// pixel): sin(pi L s) / (pi L s).
double box_transfer(double length_px, double s) {
  const double a = kPi * length_px * s;
  return std::abs(a) < 1e-6 ? 1.0 : std::sin(a) / a;
}

// Signed frequency (cycles per pixel) of DFT index k of n.
double frequency(int k, int n) {
  return (k <= n / 2 ? k : k - n) / static_cast<double>(n);
}

// The vertex of the parabola through (-1, a), (0, b), (1, c), as an offset in -0.5..0.5.
double parabola_vertex(double a, double b, double c) {
  const double curvature = a - 2 * b + c;
  return std::abs(curvature) < 1e-12 ? 0.0 : std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5);
}

double direction_angle(int k) {
  return kPi * k / kBlurDirections;
}

// Which directions are on the weaker side of the image's structure tensor (gradient energy
// along them at most the mean over all directions). A blur weakens the gradients along itself,
// while a marker's bars and dots are periodic across the motion too, and the gaps of that comb
// can notch the spectrum there as deeply as a short blur does.
std::array<bool, kBlurDirections> weak_directions(const GreyImageView& image) {
  double jxx = 0, jxy = 0, jyy = 0;
  for (int y = 1; y + 1 < image.height; ++y) {
    const std::uint8_t *up = image.row(y - 1), *row = image.row(y), *down = image.row(y + 1);
    for (int x = 1; x + 1 < image.width; ++x) {
      const double gx = row[x + 1] - row[x - 1], gy = down[x] - up[x];
      jxx += gx * gx, jxy += gx * gy, jyy += gy * gy;
    }
  }
  std::array<bool, kBlurDirections> weak{};
  for (int k = 0; k < kBlurDirections; ++k) {
    const double c = std::cos(direction_angle(k)), s = std::sin(direction_angle(k));
    weak[k] = c * c * jxx + 2 * c * s * jxy + s * s * jyy <= 0.5 * (jxx + jyy);
  }
  return weak;
}

}  // namespace

double LinearBlur::length_px() const {
  return std::hypot(dx_px, dy_px);
}

cv::Mat MotionDeblur::Storage::matrix(int rows, int cols, int type) {
  const std::size_t size = static_cast<std::size_t>(rows) * cols * CV_ELEM_SIZE(type);
  if (bytes.size() < size) bytes.resize(size);
  return cv::Mat(rows, cols, type, bytes.data());
}

void MotionDeblur::windowed_power(const GreyImageView& image) {
  const int nx = cv::getOptimalDFTSize(image.width), ny = cv::getOptimalDFTSize(image.height);
  // The image minus its mean under a Hann window, so that its borders (not periodic) add no
  // lines of their own to the spectrum.
  auto hann = [](std::vector<float>& w, int n) {
    w.resize(n);
    for (int i = 0; i < n; ++i)
      w[i] = static_cast<float>(0.5 - 0.5 * std::cos(2 * kPi * (i + 0.5) / n));
  };
  hann(hann_x_, image.width);
  hann(hann_y_, image.height);
  std::uint64_t sum = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      sum += image.row(y)[x];
  const auto mean =
      static_cast<float>(static_cast<double>(sum) / (double(image.width) * image.height));
  cv::Mat windowed = windowed_.matrix(ny, nx, CV_32F);
  windowed.setTo(0);
  for (int y = 0; y < image.height; ++y) {
    float* out = windowed.ptr<float>(y);
    const std::uint8_t* in = image.row(y);
    for (int x = 0; x < image.width; ++x)
      out[x] = (in[x] - mean) * hann_y_[y] * hann_x_[x];
  }
  cv::Mat spectrum = power_spectrum_.matrix(ny, nx, CV_32FC2);
  cv::dft(windowed, spectrum, cv::DFT_COMPLEX_OUTPUT);
  // The power of the half plane fx >= 0 (a real image's is symmetric), with each sample's
  // frequency in units of the bins.
  const int n = std::min(nx, ny), half = nx / 2 + 1;
  power_.resize(static_cast<std::size_t>(ny) * half);
  fx_.resize(half);
  fy_.resize(ny);
  for (int u = 0; u < half; ++u)
    fx_[u] = static_cast<float>(frequency(u, nx) * n);
  for (int v = 0; v < ny; ++v) {
    fy_[v] = static_cast<float>(frequency(v, ny) * n);
    const cv::Vec2f* row = spectrum.ptr<cv::Vec2f>(v);
    for (int u = 0; u < half; ++u)
      power_[static_cast<std::size_t>(v) * half + u] =
          row[u][0] * row[u][0] + row[u][1] * row[u][1];
  }
}

void MotionDeblur::directional_profiles(int bins,
                                        const std::array<bool, kBlurDirections>& searched) {
  const int half = static_cast<int>(fx_.size()), ny = static_cast<int>(fy_.size());
  profile_.assign(static_cast<std::size_t>(kBlurDirections) * bins, 0.0);
  count_.assign(profile_.size(), 0);
  const float reach = static_cast<float>(bins) - 0.5f;
  const float fx_step = half > 1 ? fx_[1] : 1.0f;
  for (int k = 0; k < kBlurDirections; ++k) {
    if (!searched[k]) continue;
    const auto c = static_cast<float>(std::cos(direction_angle(k)));
    const auto s = static_cast<float>(std::sin(direction_angle(k)));
    double* profile = profile_.data() + static_cast<std::size_t>(k) * bins;
    int* count = count_.data() + static_cast<std::size_t>(k) * bins;
    for (int v = 0; v < ny; ++v) {
      // Only the disk within the last bin's reach: no component along any direction exceeds
      // the frequency's own size.
      const float across = reach * reach - fy_[v] * fy_[v];
      if (across <= 0) continue;
      const int end = std::min(half, static_cast<int>(std::sqrt(across) / fx_step) + 1);
      const float* power = power_.data() + static_cast<std::size_t>(v) * half;
      for (int u = 0; u < end; ++u) {
        const int bin = static_cast<int>(std::abs(fx_[u] * c + fy_[v] * s) + 0.5f);
        profile[bin] += power[u];
        ++count[bin];
      }
    }
  }
}

std::optional<LinearBlur> MotionDeblur::estimate(const GreyImageView& image,
                                                 const BlurSearch& search) {
  if (image.width < 24 || image.height < 24) return std::nullopt;
  const std::array<bool, kBlurDirections> weak = weak_directions(image);
  windowed_power(image);
  // Mean power per bin of the frequency's component along each searched direction, bins of
  // 1 / n cycles per pixel (n the coarser axis's size, so that every bin holds samples), up to
  // the shortest length's notch and a quarter beyond it.
  const int n = std::min(cv::getOptimalDFTSize(image.width), cv::getOptimalDFTSize(image.height));
  const int end_bin = std::min(n / 2 - 4, static_cast<int>(std::ceil(n / search.min_length_px)));
  const int bins = end_bin + std::max(2, end_bin / 4) + 2;
  directional_profiles(bins, weak);
  auto log_power = [&](int k, int bin) {
    const std::size_t at =
        static_cast<std::size_t>((k + kBlurDirections) % kBlurDirections) * bins + bin;
    return std::log(profile_[at] / std::max(1, count_[at]) + 1e-6);
  };
  // The notch: a bin below the spectrum a quarter of its frequency to either side (a blur's
  // main lobe and first side lobe), by the most in any searched direction.
  auto depth = [&](int k, int bin) {
    const int w = std::max(2, bin / 4);
    return std::min(log_power(k, bin - w), log_power(k, bin + w)) - log_power(k, bin);
  };
  const int first_bin = std::max(2, static_cast<int>(n / search.max_length_px));
  double best = -1e9;
  int best_k = 0, best_bin = 0;
  for (int k = 0; k < kBlurDirections; ++k) {
    if (!weak[k]) continue;
    for (int bin = first_bin; bin <= end_bin; ++bin) {
      const double here = log_power(k, bin);
      if (here > log_power(k, bin - 1) || here > log_power(k, bin + 1)) continue;
      if (const double d = depth(k, bin); d > best) best = d, best_k = k, best_bin = bin;
    }
  }
  if (best < search.min_notch_depth) return std::nullopt;
  // Sub-step direction and length from the neighbours (a direction off the weak side has no
  // profile: the step itself).
  auto depth_or_floor = [&](int k) {
    return weak[(k + kBlurDirections) % kBlurDirections] ? depth(k, best_bin) : best - 1.0;
  };
  const double k_fine =
      best_k + parabola_vertex(depth_or_floor(best_k - 1), best, depth_or_floor(best_k + 1));
  const double bin_fine =
      best_bin + parabola_vertex(log_power(best_k, best_bin - 1), log_power(best_k, best_bin),
                                 log_power(best_k, best_bin + 1));
  const double length = n / bin_fine;
  if (length < search.min_length_px || length > search.max_length_px) return std::nullopt;
  const double angle = kPi * k_fine / kBlurDirections;
  return LinearBlur{length * std::cos(angle), length * std::sin(angle)};
}

void MotionDeblur::deblur(const GreyImageView& image, const LinearBlur& blur,
                          double noise_to_signal, cv::Mat& out) {
  const double length = blur.length_px();
  const double cx = length > 0 ? blur.dx_px / length : 1.0,
               cy = length > 0 ? blur.dy_px / length : 0.0;
  // Extended by the edge pixels by more than the blur's reach, so that the spectrum's wrap-around
  // joins like grey to like grey (a marker's box has paper all round).
  const int pad = static_cast<int>(std::ceil(length)) + 4;
  const int nx = cv::getOptimalDFTSize(image.width + 2 * pad);
  const int ny = cv::getOptimalDFTSize(image.height + 2 * pad);
  const cv::Mat source(image.height, image.width, CV_8U, const_cast<std::uint8_t*>(image.data),
                       static_cast<std::size_t>(image.stride));
  cv::Mat extended = extended_.matrix(ny, nx, CV_8U), padded = padded_.matrix(ny, nx, CV_32F),
          spectrum = spectrum_.matrix(ny, nx, CV_32FC2),
          restored = restored_.matrix(ny, nx, CV_32F);
  cv::copyMakeBorder(source, extended, pad, ny - image.height - pad, pad, nx - image.width - pad,
                     cv::BORDER_REPLICATE);
  extended.convertTo(padded, CV_32F);
  cv::dft(padded, spectrum, cv::DFT_COMPLEX_OUTPUT);
  // The filter depends on the frequency's component along the motion only (at most 1 / sqrt(2)
  // cycles per pixel): tabulated once, read by linear interpolation.
  constexpr int kGainSteps = 1024;
  gain_.resize(kGainSteps + 2);
  for (int i = 0; i < kGainSteps + 2; ++i) {
    const double h = box_transfer(length, static_cast<double>(i) / kGainSteps);
    gain_[i] = static_cast<float>(h / (h * h + noise_to_signal));
  }
  for (int v = 0; v < ny; ++v) {
    const double fy = frequency(v, ny);
    cv::Vec2f* row = spectrum.ptr<cv::Vec2f>(v);
    for (int u = 0; u < nx; ++u) {
      const double at = std::abs(frequency(u, nx) * cx + fy * cy) * kGainSteps;
      const int i = static_cast<int>(at);
      const auto t = static_cast<float>(at - i);
      row[u] *= gain_[i] + t * (gain_[i + 1] - gain_[i]);
    }
  }
  cv::dft(spectrum, restored, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  restored(cv::Rect(pad, pad, image.width, image.height)).convertTo(out, CV_8U);
}

std::size_t MotionDeblur::capacity_bytes() const {
  return windowed_.bytes.capacity() + power_spectrum_.bytes.capacity() +
         extended_.bytes.capacity() + padded_.bytes.capacity() + spectrum_.bytes.capacity() +
         restored_.bytes.capacity() +
         (hann_x_.capacity() + hann_y_.capacity() + power_.capacity() + fx_.capacity() +
          fy_.capacity() + gain_.capacity()) *
             sizeof(float) +
         profile_.capacity() * sizeof(double) + count_.capacity() * sizeof(int);
}

}  // namespace papertrack::vision
