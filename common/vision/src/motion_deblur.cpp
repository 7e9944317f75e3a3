#include "papertrack/vision/motion_deblur.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <vector>

namespace papertrack::vision {
namespace {

constexpr double kPi = std::numbers::pi;
// Directions of the search over half a turn (a blur and its reverse are the same box).
constexpr int kDirections = 36;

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

}  // namespace

double LinearBlur::length_px() const {
  return std::hypot(dx_px, dy_px);
}

std::optional<LinearBlur> estimate_linear_blur(const GreyImageView& image,
                                               const BlurSearch& search) {
  if (image.width < 24 || image.height < 24) return std::nullopt;
  const int nx = cv::getOptimalDFTSize(image.width), ny = cv::getOptimalDFTSize(image.height);
  // The image minus its mean under a Hann window, so that its borders (not periodic) add no
  // lines of their own to the spectrum.
  double mean = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      mean += image.row(y)[x];
  mean /= static_cast<double>(image.width) * image.height;
  auto hann = [](int i, int n) { return 0.5 - 0.5 * std::cos(2 * kPi * (i + 0.5) / n); };
  cv::Mat windowed(ny, nx, CV_32F, cv::Scalar(0));
  for (int y = 0; y < image.height; ++y) {
    float* out = windowed.ptr<float>(y);
    const double wy = hann(y, image.height);
    for (int x = 0; x < image.width; ++x)
      out[x] = static_cast<float>((image.row(y)[x] - mean) * wy * hann(x, image.width));
  }
  cv::Mat spectrum;
  cv::dft(windowed, spectrum, cv::DFT_COMPLEX_OUTPUT);

  // Mean power per bin of the frequency's component along each direction, bins of 1 / n
  // cycles per pixel (the coarser axis's spacing, so that every bin holds samples), folded
  // (the power of a real image is symmetric). Only up to the shortest length's notch and a
  // margin beyond it.
  const int n = std::min(nx, ny);
  const int last_bin = std::min(n / 2, static_cast<int>(1.5 * n / search.min_length_px) + 2);
  std::vector<double> power(static_cast<std::size_t>(kDirections) * (last_bin + 1), 0.0);
  std::vector<int> count(power.size(), 0);
  std::array<double, kDirections> cos_k{}, sin_k{};
  for (int k = 0; k < kDirections; ++k)
    cos_k[k] = std::cos(kPi * k / kDirections), sin_k[k] = std::sin(kPi * k / kDirections);
  for (int v = 0; v < ny; ++v) {
    const double fy = frequency(v, ny);
    const cv::Vec2f* row = spectrum.ptr<cv::Vec2f>(v);
    for (int u = 0; u < nx; ++u) {
      const double fx = frequency(u, nx);
      if (std::hypot(fx, fy) * n > last_bin + 0.5) continue;
      const double p = double(row[u][0]) * row[u][0] + double(row[u][1]) * row[u][1];
      for (int k = 0; k < kDirections; ++k) {
        const int bin = static_cast<int>(std::lround(std::abs(fx * cos_k[k] + fy * sin_k[k]) * n));
        const std::size_t at = static_cast<std::size_t>(k) * (last_bin + 1) + bin;
        power[at] += p;
        ++count[at];
      }
    }
  }
  auto log_power = [&](int k, int bin) {
    const std::size_t at =
        static_cast<std::size_t>((k + kDirections) % kDirections) * (last_bin + 1) + bin;
    return std::log(power[at] / std::max(1, count[at]) + 1e-6);
  };
  // The notch: a bin below the spectrum a quarter of its frequency to either side (a blur's
  // main lobe and first side lobe), by the most in any direction.
  const int first_bin = std::max(2, static_cast<int>(n / search.max_length_px));
  const int end_bin = std::min(last_bin - 1, static_cast<int>(std::ceil(n / search.min_length_px)));
  auto depth = [&](int k, int bin) {
    const int w = std::max(2, bin / 4);
    if (bin + w > last_bin) return -1e9;
    return std::min(log_power(k, bin - w), log_power(k, bin + w)) - log_power(k, bin);
  };
  // A blur weakens the gradients along itself: only directions on the weaker side of the
  // image's structure tensor are searched. A marker's bars and dots are periodic across the
  // motion too, and the gaps of that comb can notch the spectrum as deeply as a short blur.
  double jxx = 0, jxy = 0, jyy = 0;
  for (int y = 1; y + 1 < image.height; ++y)
    for (int x = 1; x + 1 < image.width; ++x) {
      const double gx = image.row(y)[x + 1] - image.row(y)[x - 1];
      const double gy = image.row(y + 1)[x] - image.row(y - 1)[x];
      jxx += gx * gx, jxy += gx * gy, jyy += gy * gy;
    }
  auto weak_side = [&](int k) {
    const double c = cos_k[(k + kDirections) % kDirections],
                 s = sin_k[(k + kDirections) % kDirections];
    return c * c * jxx + 2 * c * s * jxy + s * s * jyy <= 0.5 * (jxx + jyy);
  };
  double best = -1e9;
  int best_k = 0, best_bin = 0;
  for (int k = 0; k < kDirections; ++k)
    for (int bin = first_bin; bin <= end_bin && weak_side(k); ++bin) {
      const double here = log_power(k, bin);
      if (here > log_power(k, bin - 1) || here > log_power(k, bin + 1)) continue;
      if (const double d = depth(k, bin); d > best) best = d, best_k = k, best_bin = bin;
    }
  if (best < search.min_notch_depth) return std::nullopt;
  const double k_fine =
      best_k + parabola_vertex(depth(best_k - 1, best_bin), best, depth(best_k + 1, best_bin));
  const double bin_fine =
      best_bin + parabola_vertex(log_power(best_k, best_bin - 1), log_power(best_k, best_bin),
                                 log_power(best_k, best_bin + 1));
  const double length = n / bin_fine;
  if (length < search.min_length_px || length > search.max_length_px) return std::nullopt;
  const double angle = kPi * k_fine / kDirections;
  return LinearBlur{length * std::cos(angle), length * std::sin(angle)};
}

void deblur(const GreyImageView& image, const LinearBlur& blur, double noise_to_signal,
            DeblurBuffers& buffers, cv::Mat& out) {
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
  cv::Mat extended;
  cv::copyMakeBorder(source, extended, pad, ny - image.height - pad, pad, nx - image.width - pad,
                     cv::BORDER_REPLICATE);
  extended.convertTo(buffers.padded, CV_32F);
  cv::dft(buffers.padded, buffers.spectrum, cv::DFT_COMPLEX_OUTPUT);
  for (int v = 0; v < ny; ++v) {
    const double fy = frequency(v, ny);
    cv::Vec2f* row = buffers.spectrum.ptr<cv::Vec2f>(v);
    for (int u = 0; u < nx; ++u) {
      const double h = box_transfer(length, frequency(u, nx) * cx + fy * cy);
      const auto g = static_cast<float>(h / (h * h + noise_to_signal));
      row[u] *= g;
    }
  }
  cv::dft(buffers.spectrum, buffers.restored,
          cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
  buffers.restored(cv::Rect(pad, pad, image.width, image.height)).convertTo(out, CV_8U);
}

}  // namespace papertrack::vision
