#include "papertrack/sim/image_effects.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

#include "papertrack/sim/coverage_raster.hpp"

namespace papertrack::sim {
namespace {

void check_type(const cv::Mat& image, const char* what) {
  if (image.empty() || (image.type() != CV_8UC1 && image.type() != CV_32FC1))
    throw std::invalid_argument(std::string(what) +
                                ": image must be a non-empty CV_8UC1 or CV_32FC1");
}

// Calls f(value) -> new value for every pixel, in float, rounding back for 8-bit images.
template <class F>
void transform_pixels(cv::Mat& image, F&& f) {
  for (int y = 0; y < image.rows; ++y) {
    if (image.type() == CV_32FC1) {
      float* p = image.ptr<float>(y);
      for (int x = 0; x < image.cols; ++x)
        p[x] = static_cast<float>(f(x, y, double(p[x])));
    } else {
      std::uint8_t* p = image.ptr<std::uint8_t>(y);
      for (int x = 0; x < image.cols; ++x)
        p[x] = cv::saturate_cast<std::uint8_t>(f(x, y, double(p[x])));
    }
  }
}

// Polygon of a stadium (a rectangle with semicircular ends) from a to b, radius r.
std::vector<Point2> capsule(Point2 a, Point2 b, double r) {
  const double angle = std::atan2(b.y - a.y, b.x - a.x);
  constexpr int kArc = 16;
  std::vector<Point2> poly;
  for (int end = 0; end < 2; ++end) {
    const Point2 c = end == 0 ? b : a;
    const double start = angle - std::numbers::pi / 2 + end * std::numbers::pi;
    for (int i = 0; i <= kArc; ++i) {
      const double t = start + std::numbers::pi * i / kArc;
      poly.push_back({c.x + r * std::cos(t), c.y + r * std::sin(t)});
    }
  }
  return poly;
}

std::vector<Point2> ellipse(Point2 c, Point2 axis_u, double ru, double rv, int n) {
  const Point2 axis_v{-axis_u.y, axis_u.x};
  std::vector<Point2> poly;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    const double u = ru * std::cos(t), v = rv * std::sin(t);
    poly.push_back({c.x + u * axis_u.x + v * axis_v.x, c.y + u * axis_u.y + v * axis_v.y});
  }
  return poly;
}

}  // namespace

cv::Mat to_grey8(const cv::Mat& image) {
  check_type(image, "to_grey8");
  if (image.type() == CV_8UC1) return image.clone();
  cv::Mat out;
  image.convertTo(out, CV_8U);  // saturate_cast: rounds to nearest and clamps to 0..255
  return out;
}

void gaussian_blur(cv::Mat& image, double sigma_px) {
  check_type(image, "gaussian_blur");
  if (!(sigma_px > 0)) return;
  cv::GaussianBlur(image, image, cv::Size(), sigma_px, sigma_px, cv::BORDER_REPLICATE);
}

int point_spread_radius_px(double sigma_px, Point2 motion_px, double defocus_radius_px) {
  const double motion = std::hypot(motion_px.x, motion_px.y);
  for (const double v : {sigma_px, defocus_radius_px, motion})
    if (!(v >= 0) || !std::isfinite(v))
      throw std::invalid_argument("point_spread_kernel: blur sizes must be finite and >= 0");
  const int radius = static_cast<int>(std::ceil(4 * sigma_px + motion / 2 + defocus_radius_px)) + 1;
  if (radius > 511) throw std::invalid_argument("point_spread_kernel: kernel over 1023 px");
  return radius;
}

cv::Mat point_spread_kernel(double sigma_px, Point2 motion_px, double defocus_radius_px) {
  const int radius = point_spread_radius_px(sigma_px, motion_px, defocus_radius_px);
  const double motion = std::hypot(motion_px.x, motion_px.y);
  cv::Mat kernel(2 * radius + 1, 2 * radius + 1, CV_32FC1, cv::Scalar(0));
  const int samples = motion > 1e-3 ? std::max(2, static_cast<int>(std::ceil(motion * 8))) : 1;
  const bool disc = defocus_radius_px >= 0.1;  // below a tenth of a pixel the disc is a point
  constexpr int kSub = 8;                      // the disc's pixel coverage from 8 x 8 sub-samples
  const double r2 = defocus_radius_px * defocus_radius_px;
  for (int q = 0; q < samples; ++q) {
    const double k = samples == 1 ? 0.0 : (q + 0.5) / samples - 0.5;
    const double mx = k * motion_px.x + radius, my = k * motion_px.y + radius;
    if (disc) {
      const int reach = static_cast<int>(std::ceil(defocus_radius_px)) + 1;
      for (int ky = std::max(0, int(my) - reach); ky <= std::min(2 * radius, int(my) + reach); ++ky)
        for (int kx = std::max(0, int(mx) - reach); kx <= std::min(2 * radius, int(mx) + reach);
             ++kx) {
          int inside = 0;
          for (int sy = 0; sy < kSub; ++sy)
            for (int sx = 0; sx < kSub; ++sx) {
              const double dx = kx - 0.5 + (sx + 0.5) / kSub - mx;
              const double dy = ky - 0.5 + (sy + 0.5) / kSub - my;
              inside += dx * dx + dy * dy <= r2;
            }
          kernel.at<float>(ky, kx) += static_cast<float>(inside) / (kSub * kSub);
        }
    } else if (sigma_px > 0) {
      // Each position of the motion spread by the optics' Gaussian, evaluated exactly.
      for (int ky = 0; ky <= 2 * radius; ++ky)
        for (int kx = 0; kx <= 2 * radius; ++kx)
          kernel.at<float>(ky, kx) += static_cast<float>(std::exp(
              -((kx - mx) * (kx - mx) + (ky - my) * (ky - my)) / (2 * sigma_px * sigma_px)));
    } else {
      const int ix = static_cast<int>(std::floor(mx)), iy = static_cast<int>(std::floor(my));
      const float fx = static_cast<float>(mx - ix), fy = static_cast<float>(my - iy);
      kernel.at<float>(iy, ix) += (1 - fx) * (1 - fy);
      kernel.at<float>(iy, ix + 1) += fx * (1 - fy);
      kernel.at<float>(iy + 1, ix) += (1 - fx) * fy;
      kernel.at<float>(iy + 1, ix + 1) += fx * fy;
    }
  }
  if (disc && sigma_px > 0)
    cv::GaussianBlur(kernel, kernel, cv::Size(2 * radius + 1, 2 * radius + 1), sigma_px, sigma_px,
                     cv::BORDER_CONSTANT);
  kernel /= cv::sum(kernel)[0];
  return kernel;
}

void camera_blur(cv::Mat& image, double sigma_px, Point2 motion_px, double defocus_radius_px) {
  check_type(image, "camera_blur");
  if (std::hypot(motion_px.x, motion_px.y) <= 1e-3 && defocus_radius_px < 0.1)
    return gaussian_blur(image, sigma_px);
  const cv::Mat kernel = point_spread_kernel(sigma_px, motion_px, defocus_radius_px);
  cv::filter2D(image, image, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
}

void add_gaussian_noise(cv::Mat& image, double sigma_grey, std::uint32_t seed,
                        double shot_noise_gain) {
  check_type(image, "add_gaussian_noise");
  if (!(sigma_grey > 0) && !(shot_noise_gain > 0)) return;
  std::mt19937 rng(seed);
  constexpr double kTwoTo32 = 4294967296.0;
  double spare = 0;
  bool have_spare = false;
  const auto normal = [&] {
    if (have_spare) {
      have_spare = false;
      return spare;
    }
    const double u1 = (static_cast<double>(rng()) + 0.5) / kTwoTo32;  // in (0, 1): log is finite
    const double u2 = static_cast<double>(rng()) / kTwoTo32;
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare = r * std::sin(2 * std::numbers::pi * u2);
    have_spare = true;
    return r * std::cos(2 * std::numbers::pi * u2);
  };
  const double read_variance = sigma_grey > 0 ? sigma_grey * sigma_grey : 0.0;
  shot_noise_gain = std::max(shot_noise_gain, 0.0);
  transform_pixels(image, [&](int, int, double v) {
    return v + std::sqrt(read_variance + shot_noise_gain * std::max(v, 0.0)) * normal();
  });
}

void apply_illumination(cv::Mat& image, const IlluminationGradient& g) {
  check_type(image, "apply_illumination");
  if (!(g.ratio >= 1.0) || !std::isfinite(g.ratio))
    throw std::invalid_argument("apply_illumination: ratio must be a finite number >= 1");
  if (g.ratio == 1.0 || image.total() < 2) return;
  const IlluminationGains gains = illumination_gains(g, image.cols, image.rows);
  transform_pixels(image,
                   [&](int x, int y, double v) { return v * gains.column[x] * gains.row[y]; });
}

IlluminationGains illumination_gains(const IlluminationGradient& g, int width_px, int height_px) {
  IlluminationGains gains{std::vector<double>(std::max(0, width_px), 1.0),
                          std::vector<double>(std::max(0, height_px), 1.0)};
  if (g.ratio == 1.0) return gains;
  const double a = g.direction_deg * std::numbers::pi / 180.0;
  const double dx = std::cos(a), dy = std::sin(a);
  // Extent of the frame (pixel centres) along the direction.
  double t_min = 0, t_max = 0;
  for (const double cx : {0.0, width_px - 1.0})
    for (const double cy : {0.0, height_px - 1.0}) {
      t_min = std::min(t_min, cx * dx + cy * dy);
      t_max = std::max(t_max, cx * dx + cy * dy);
    }
  if (!(t_max > t_min)) return gains;  // a single pixel
  // gain = ratio^-(t - t_min) / (t_max - t_min) = exp(k (x dx + y dy - t_min)): separable.
  const double k = -std::log(g.ratio) / (t_max - t_min);
  for (int x = 0; x < width_px; ++x)
    gains.column[x] = std::exp(k * x * dx);
  for (int y = 0; y < height_px; ++y)
    gains.row[y] = std::exp(k * (y * dy - t_min));
  return gains;
}

Occluder disc_occluder(Point2 center_px, double radius_px, double grey) {
  if (!(radius_px > 0)) throw std::invalid_argument("disc_occluder: radius must be > 0");
  const int n = std::clamp(static_cast<int>(std::ceil(2 * std::numbers::pi * radius_px)), 32, 4096);
  // Vertices slightly outside the circle so that the polygon's area is the disc's.
  const double r =
      radius_px * std::sqrt(2 * std::numbers::pi / (n * std::sin(2 * std::numbers::pi / n)));
  return {{ellipse(center_px, {1, 0}, r, r, n)}, grey};
}

Occluder hand_occluder(Point2 c, double w, double pointing_deg, double grey) {
  if (!(w > 0)) throw std::invalid_argument("hand_occluder: palm width must be > 0");
  const double a = pointing_deg * std::numbers::pi / 180.0;
  const Point2 along{std::sin(a), -std::cos(a)};  // towards the finger tips
  const Point2 across{std::cos(a), std::sin(a)};  // towards the thumb
  const auto at = [&](double u_across, double v_along) {
    return Point2{c.x + w * (u_across * across.x + v_along * along.x),
                  c.y + w * (u_across * across.y + v_along * along.y)};
  };
  Occluder hand{{}, grey};
  hand.polygons_px.push_back(ellipse(c, across, 0.5 * w, 0.6 * w, 96));
  struct Finger {
    double across, length;
  };
  for (const Finger f :
       {Finger{-0.36, 0.62}, Finger{-0.12, 0.80}, Finger{0.12, 0.85}, Finger{0.36, 0.75}})
    hand.polygons_px.push_back(capsule(at(f.across, 0.35), at(f.across, 0.35 + f.length), 0.1 * w));
  hand.polygons_px.push_back(capsule(at(0.35, -0.1), at(0.8, 0.3), 0.12 * w));
  return hand;
}

void draw_occluder(cv::Mat& image, const Occluder& occluder) {
  check_type(image, "draw_occluder");
  CoverageRaster raster(image.size());
  for (const auto& polygon : occluder.polygons_px)
    raster.add_polygon(polygon, 1.0);
  cv::Mat coverage;
  raster.resolve_union(coverage);
  transform_pixels(image, [&](int x, int y, double v) {
    const double c = coverage.at<float>(y, x);
    return v + c * (occluder.grey - v);
  });
}

void apply_effects(cv::Mat& image, const ImageEffects& effects) {
  for (const Occluder& o : effects.occluders)
    draw_occluder(image, o);
  apply_illumination(image, effects.illumination);
  camera_blur(image, effects.blur_sigma_px, effects.motion_blur_px, effects.defocus_radius_px);
  add_gaussian_noise(image, effects.noise_sigma_grey, effects.noise_seed, effects.shot_noise_gain);
}

}  // namespace papertrack::sim
