#include "papertrack/vision/marker_detector.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "papertrack/vision/local_threshold.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "papertrack/vision/median_filter.hpp"
#include "papertrack/vision/motion_deblur.hpp"
#include "papertrack/vision/region_graph.hpp"

namespace papertrack::vision {
namespace {

using markers::kBarCount;

// Bar-spacing limits, in marker units (see evaluate()).
constexpr double kMaxBarThirdDifference = 1.0;
constexpr double kMaxBarSecondDifference = 1.5;
constexpr double kMaxBarAcrossAsymmetry = 0.6;
constexpr double kMaxBarSagitta = 1.2;
// The largest ratio of the image scales at a bar's two ends (BarFrame): 1.15 for a flat marker
// seen at 70 degrees from 0.5 m, about 1.7 for one bent to 80 mm radius across its bars at 50.
constexpr double kMaxBarScaleRatio = 2.5;
using Clock = std::chrono::steady_clock;
// How dark an empty dot place may look, as a fraction of the mean darkness of the marker's dots.
constexpr double kMaxEmptyPlaceDarkness = 0.3;
// A region holding more children than two markers' bars might be several merged markers.
constexpr int kMaxRetryChildren = 2 * kBarCount + 4;
// The Wiener filter's noise-to-signal power ratio for a deblurred box: it caps the gain at the
// blur's near-zero frequencies (at most 1 / (2 sqrt(K))), where only noise would be amplified.
constexpr double kDeblurNoiseToSignal = 0.02;
// The side of the square on which a box's blur is measured (MotionDeblur::estimate()).
constexpr int kBlurWindowPx = 128;

// An axis-aligned pixel box.
struct PixelBox {
  int x = 0, y = 0, width = 0, height = 0;
};
PixelBox grown(const PixelBox& b, int by, const GreyImageView& image) {
  const int x0 = std::max(0, b.x - by), y0 = std::max(0, b.y - by);
  const int x1 = std::min(image.width, b.x + b.width + by);
  const int y1 = std::min(image.height, b.y + b.height + by);
  return {x0, y0, x1 - x0, y1 - y0};
}

// Levels of the second pass between ink (0) and paper (1), tried in turn until one reads a marker,
// first with the 3x3 median, then without it: on a strongly foreshortened marker the one-unit
// gaps are 1.5-2 px wide, and the median closes a one-pixel line of them (3 of its 9 pixels)
// however right the level.
struct SecondPassTry {
  double level;
  bool median;
};
constexpr std::array<SecondPassTry, 5> kSecondPassTries{
    {{0.5, true}, {0.4, true}, {0.6, true}, {0.5, false}, {0.6, false}}};

// The ink and paper greys of a box: its 5th and 95th percentiles.
std::pair<int, int> ink_and_paper(const GreyImageView& crop) {
  std::array<std::uint32_t, 256> histogram{};
  for (int y = 0; y < crop.height; ++y) {
    const std::uint8_t* row = crop.row(y);
    for (int x = 0; x < crop.width; ++x)
      ++histogram[row[x]];
  }
  const std::uint32_t total = static_cast<std::uint32_t>(crop.width) * crop.height;
  auto percentile = [&](std::uint32_t rank) {
    std::uint32_t seen = 0;
    for (int v = 0; v < 256; ++v)
      if ((seen += histogram[v]) > rank) return v;
    return 255;
  };
  return {percentile(total / 20), percentile(total - total / 20 - 1)};
}

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct Vec2 {
  double x = 0, y = 0;
  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double s) const { return {x * s, y * s}; }
  double dot(Vec2 o) const { return x * o.x + y * o.y; }
  double cross(Vec2 o) const { return x * o.y - y * o.x; }
  double norm() const { return std::sqrt(x * x + y * y); }
};

Point2 to_point(Vec2 v) {
  return {v.x, v.y};
}

// Symmetric 2x2 matrix [xx xy; xy yy].
struct Sym2 {
  double xx = 0, xy = 0, yy = 0;
  Sym2 operator+(const Sym2& o) const { return {xx + o.xx, xy + o.xy, yy + o.yy}; }
  Sym2 operator-(const Sym2& o) const { return {xx - o.xx, xy - o.xy, yy - o.yy}; }
  Sym2 operator*(double s) const { return {xx * s, xy * s, yy * s}; }
  double frobenius() const { return std::sqrt(xx * xx + 2 * xy * xy + yy * yy); }
  static Sym2 outer(Vec2 v) { return {v.x * v.x, v.x * v.y, v.y * v.y}; }
};

// Largest eigenvalue and its unit eigenvector, plus the smallest eigenvalue.
struct Eigen2 {
  double max_value, min_value;
  Vec2 max_vector;
};
Eigen2 eigen(const Sym2& m) {
  const double mean = 0.5 * (m.xx + m.yy);
  const double radius = std::hypot(0.5 * (m.xx - m.yy), m.xy);
  const double angle = 0.5 * std::atan2(2 * m.xy, m.xx - m.yy);
  return {mean + radius, mean - radius, {std::cos(angle), std::sin(angle)}};
}

// Zeroth, first and second moments of a set of pixels (pixel-centre coordinates).
struct Moments {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;

  void add_run(const Run& run, int y) {
    // Sums over x = x0 .. x1-1 of 1, x and x^2, in closed form.
    const double a = run.x0, b = run.x1 - 1.0, len = b - a + 1;
    const double s1 = 0.5 * (a + b) * len;
    const double s2 = (b * (b + 1) * (2 * b + 1) - (a - 1) * a * (2 * a - 1)) / 6.0;
    n += len;
    sx += s1;
    sy += len * y;
    sxx += s2;
    sxy += s1 * y;
    syy += len * static_cast<double>(y) * y;
  }
  void add(const Moments& o) {
    n += o.n, sx += o.sx, sy += o.sy, sxx += o.sxx, sxy += o.sxy, syy += o.syy;
  }
  Vec2 centroid() const { return {sx / n, sy / n}; }
  Sym2 covariance() const {
    const Vec2 c = centroid();
    return {sxx / n - c.x * c.x, sxy / n - c.x * c.y, syy / n - c.y * c.y};
  }
};

Moments region_moments(const RegionGraph& graph, std::int32_t id) {
  Moments m;
  for (std::uint32_t k = graph.region(id).first_run; k != RegionGraph::kEndOfRuns;
       k = graph.next_run(k))
    m.add_run(graph.run(k), graph.run_row(k));
  return m;
}

// Mean grey level over a region's own pixels, on about `rows` of its rows: the contrast check
// needs a level, not every pixel, and large markers must not cost more than small ones.
double region_mean_grey(const RegionGraph& graph, std::int32_t id, const GreyImageView& image,
                        int rows) {
  const Region& region = graph.region(id);
  const int stride = std::max(1, (region.max_y - region.min_y + 1) / rows);
  std::uint64_t sum = 0, count = 0;
  for (std::uint32_t k = region.first_run; k != RegionGraph::kEndOfRuns; k = graph.next_run(k)) {
    if ((graph.run_row(k) - region.min_y) % stride != 0) continue;
    const Run run = graph.run(k);
    const std::uint8_t* row = image.row(graph.run_row(k));
    for (int x = run.x0; x < run.x1; ++x)
      sum += row[x];
    count += run.x1 - run.x0;
  }
  return count ? static_cast<double>(sum) / static_cast<double>(count) : 0.0;
}

// floor and ceil for window bounds well inside +-2^20 px: a cast after an integer shift, cheaper
// than the library calls where SSE4.1's rounding is not assumed.
inline int fast_floor(double v) {
  return static_cast<int>(std::clamp(v, -1e6, 1e6) + 1048576.0) - 1048576;
}
inline int fast_ceil(double v) {
  return -fast_floor(-v);
}

// Pixel sums over x = x0 .. x1 of one row: count, sum of x, sum of I and of I x.
struct RowSums {
  double n = 0, sx = 0, si = 0, six = 0;
};
RowSums row_sums(const std::uint8_t* row, int x0, int x1) {
  RowSums s;
  if (x1 < x0) return s;
  std::int32_t si = 0, six = 0;  // a row of a dot window is far below 2^31 / (255 * 65535)
  for (int x = x0; x <= x1; ++x) {
    si += row[x];
    six += row[x] * (x - x0);
  }
  s.n = x1 - x0 + 1;
  s.sx = 0.5 * (x0 + x1) * s.n;
  s.si = si;
  s.six = six + static_cast<double>(si) * x0;
  return s;
}

// Sub-pixel centre of a dot: the centroid of its ink, (background - I) times the face's polarity,
// over the pixels within about a unit of the estimate along both marker axes (a parallelogram in
// the image, clear of the neighbouring dots and the bar's edge 1.5 units away however the marker
// is turned or sheared), re-centred on the estimate until it settles. The background is measured
// on the window's outer ring, whose pixels lie wholly beyond the dot's edge, so the weights there
// are zero-mean noise and the window's own shape cannot pull the estimate. The ring is at least
// a pixel thick, so that it holds pixel centres on small markers too. Every sum is over whole row
// segments of integers, so it vectorises.
Vec2 refined_dot_center(const GreyImageView& image, Vec2 start, Vec2 ex, Vec2 ey, double polarity,
                        double fallback_background) {
  // Limits in marker units along each axis, from that axis's pixels per unit: the inner edge a
  // pixel and a margin beyond the dot, the outer one a pixel further, and both clear of the
  // neighbours (1.5 units) by a pixel even when the estimate is still off by a few tenths.
  auto limits = [](double px_per_unit) {
    const double inner = std::max(0.75, 0.5 + 0.9 / px_per_unit);
    return std::pair{inner,
                     std::min(1.5 - 0.9 / px_per_unit, std::max(1.0, inner + 1.0 / px_per_unit))};
  };
  const auto [inner_a, outer_a] = limits(ex.norm());
  const auto [inner_b, outer_b] = limits(ey.norm());
  const double det = ex.cross(ey);
  if (!(std::abs(det) > 1e-9) || !std::isfinite(start.x) || !std::isfinite(start.y)) return start;
  // Rows of the inverse of [ex ey]: local (a, b) of an image offset d is (ia . d, ib . d).
  const Vec2 ia{ey.y / det, -ey.x / det}, ib{-ex.y / det, ex.x / det};
  const double reach_y = outer_a * std::abs(ex.y) + outer_b * std::abs(ey.y);
  // Along a row, a(x) = a0 + ia.x dx; the dx where |a| <= limit_a and |b| <= limit_b form one
  // interval. The reciprocals are taken once: this runs for every row of every dot.
  // A bound whose line runs (nearly) along the row is no bound on x; the window's own extent
  // in x caps the interval either way.
  const double reach_x = outer_a * std::abs(ex.x) + outer_b * std::abs(ey.x) + 1.0;
  const double inv_ax = std::abs(ia.x) * reach_x < 1e-6 ? 0.0 : 1.0 / ia.x;
  const double inv_bx = std::abs(ib.x) * reach_x < 1e-6 ? 0.0 : 1.0 / ib.x;
  auto clip = [](double value0, double inv, double limit, double& lo, double& hi) {
    if (inv == 0.0) {
      if (std::abs(value0) > limit) hi = lo - 1;
      return;
    }
    const double x1 = (-limit - value0) * inv, x2 = (limit - value0) * inv;
    lo = std::max(lo, std::min(x1, x2));
    hi = std::min(hi, std::max(x1, x2));
  };
  auto interval = [&](double a0, double b0, double limit_a, double limit_b, double& lo,
                      double& hi) {
    lo = -reach_x, hi = reach_x;
    clip(a0, inv_ax, limit_a, lo, hi);
    clip(b0, inv_bx, limit_b, lo, hi);
  };
  Vec2 c = start;
  // The binary centroid starts within a few tenths of a pixel; one step takes it to hundredths
  // where the ring is clean. Small markers (under 3 px per unit) take a second step.
  const int iterations = std::min(ex.norm(), ey.norm()) < 3.0 ? 2 : 1;
  for (int iteration = 0; iteration < iterations; ++iteration) {
    const int y0 = fast_floor(c.y - reach_y), y1 = fast_ceil(c.y + reach_y);
    if (y0 < 0 || y1 >= image.height) return c;
    double n = 0, sx = 0, sy = 0, si = 0, six = 0, siy = 0, n_in = 0, si_in = 0;
    for (int y = y0; y <= y1; ++y) {
      const double dy = y - c.y, a0 = ia.y * dy, b0 = ib.y * dy;
      double lo, hi;
      interval(a0, b0, outer_a, outer_b, lo, hi);
      const int x0 = fast_ceil(c.x + lo), x1 = fast_floor(c.x + hi);
      if (x1 < x0) continue;
      if (x0 < 0 || x1 >= image.width) return c;
      const std::uint8_t* row = image.row(y);
      const RowSums all = row_sums(row, x0, x1);
      n += all.n, sx += all.sx, sy += all.n * y;
      si += all.si, six += all.six, siy += all.si * y;
      interval(a0, b0, inner_a, inner_b, lo, hi);
      const int i0 = fast_ceil(c.x + lo), i1 = fast_floor(c.x + hi);
      const RowSums inner = row_sums(row, std::max(i0, x0), std::min(i1, x1));
      n_in += inner.n, si_in += inner.si;
    }
    // Markers too small for a clean ring (under ~4 px per unit) use the bar's mean level.
    const bool ring_ok =
        outer_a - inner_a > 0.9 / ex.norm() && outer_b - inner_b > 0.9 / ey.norm() && n - n_in >= 8;
    const double background = ring_ok ? (si - si_in) / (n - n_in) : fallback_background;
    const double sw = polarity * (background * n - si);
    if (!(sw > 0)) return start;
    const Vec2 next{polarity * (background * sx - six) / sw,
                    polarity * (background * sy - siy) / sw};
    const Vec2 moved = next - start;
    if (std::abs(ia.dot(moved)) > 0.5 || std::abs(ib.dot(moved)) > 0.5) return start;  // ran off
    const bool settled = (next - c).norm() < 0.01;
    c = next;
    if (settled) break;
  }
  return c;
}

// Bilinear grey level at a pixel-centre position; -1 outside the image.
double grey_at(const GreyImageView& image, Vec2 p) {
  const int x = fast_floor(p.x), y = fast_floor(p.y);
  if (x < 0 || y < 0 || x + 1 >= image.width || y + 1 >= image.height) return -1.0;
  const double fx = p.x - x, fy = p.y - y;
  const std::uint8_t* r0 = image.row(y);
  const std::uint8_t* r1 = image.row(y + 1);
  return (1 - fy) * ((1 - fx) * r0[x] + fx * r0[x + 1]) + fy * ((1 - fx) * r1[x] + fx * r1[x + 1]);
}

// Position along the bar axis of the marker centre (local y = 8.5) from the four bar centres at
// local y = 2.5, 6.5, 10.5, 14.5, with a 1D projective map s = (a t + b) / (c t + 1): exact under
// perspective where the plain midpoint of B1 and B2 is not.
double projective_center_offset(const std::array<double, kBarCount>& s) {
  // Least squares on a t + b - c t s = s.
  double m[3][3] = {}, r[3] = {};
  for (int i = 0; i < kBarCount; ++i) {
    const double t = markers::bar_center_units(i).y;
    const double row[3] = {t, 1.0, -t * s[i]};
    for (int p = 0; p < 3; ++p) {
      for (int q = 0; q < 3; ++q)
        m[p][q] += row[p] * row[q];
      r[p] += row[p] * s[i];
    }
  }
  // Cramer's rule on the 3x3 normal equations.
  auto det3 = [](double a[3][3]) {
    return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
           a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
           a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  };
  const double d = det3(m);
  const double t_c = markers::marker_center_units().y;
  if (std::abs(d) < 1e-12) return 0.5 * (s[1] + s[2]);
  double sol[3];
  for (int k = 0; k < 3; ++k) {
    double mk[3][3];
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q)
        mk[p][q] = q == k ? r[p] : m[p][q];
    sol[k] = det3(mk) / d;
  }
  const double denominator = sol[2] * t_c + 1.0;
  if (std::abs(denominator) < 1e-6) return 0.5 * (s[1] + s[2]);
  return (sol[0] * t_c + sol[1]) / denominator;
}

// The image of the marker's centre under the homography that maps the dots' marker-local
// positions onto their refined image centres (least squares with h33 = 1, in coordinates centred
// on `guess` and scaled by `unit` for conditioning). Nothing when the dots do not span the plane.
std::optional<Vec2> dot_homography_center(const DetectedMarker& marker,
                                          const std::array<int, kBarCount>& counts, Vec2 guess,
                                          double unit) {
  using Mat8 = Eigen::Matrix<double, 8, 8>;
  using Vec8 = Eigen::Matrix<double, 8, 1>;
  const markers::Point2 mc = markers::marker_center_units();
  Mat8 normal = Mat8::Zero();
  Vec8 rhs = Vec8::Zero();
  double spread_x = 0;
  for (const DetectedDot& d : marker.dots()) {
    const markers::Point2 local = markers::dot_center_units(d.bar, counts[d.bar], d.index);
    const double x = local.x - mc.x, y = local.y - mc.y;
    const double u = (d.center_px.x - guess.x) / unit, v = (d.center_px.y - guess.y) / unit;
    spread_x = std::max(spread_x, std::abs(x));
    // u (h7 x + h8 y + 1) = h1 x + h2 y + h3, and likewise for v.
    Vec8 a, b;
    a << x, y, 1, 0, 0, 0, -u * x, -u * y;
    b << 0, 0, 0, x, y, 1, -v * x, -v * y;
    normal += a * a.transpose() + b * b.transpose();
    rhs += a * u + b * v;
  }
  if (marker.dot_count < 5 || spread_x < 1.0) return std::nullopt;
  const Eigen::FullPivLU<Mat8> lu(normal);
  if (lu.rank() < 8) return std::nullopt;
  const Vec8 h = lu.solve(rhs);
  // The centre is the local origin: (h3, h6) / 1.
  const Vec2 c{guess.x + h(2) * unit, guess.y + h(5) * unit};
  if (!std::isfinite(c.x) || !std::isfinite(c.y) || (c - guess).norm() > unit) return std::nullopt;
  return c;
}

// Where the places along one bar are in the image: the bar's axis through its centroid, the
// images of its two ends (local x = 1 and 12, 5.5 units of its own long axis either side, from
// its shape) and a 1D projective map between them, t = u / (u + q (1 - u)) with
// u = (x - 1) / 11, whose end scales differ by q^2. This is the exact form of a line's image
// under perspective and a close one of a bar bent about generators across it, where a single
// affine frame of the marker puts the places of a strongly foreshortened marker a unit off. The
// bar's axis and ends come from its own region, the one q from all the marker's dots, so a dot a
// unit out of place still stands out.
struct BarFrame {
  Vec2 origin, axis, ey;  // centroid, unit vector along +x, image step per unit of marker y
  double s_lo = 0, s_hi = 0, q = 1.0;

  double t_of(double x) const {
    const double u = (x - markers::bar_rect_units(0).x0) / markers::kBarWidthUnits;
    return u / (u + q * (1 - u));
  }
  Vec2 at(double x) const { return origin + axis * (s_lo + t_of(x) * (s_hi - s_lo)); }
  // The residual of an image point from the place of x, along the bar and across it, in marker
  // units: along it at the map's own scale at x.
  Vec2 residual_units(Vec2 c, double x) const {
    const double u = (x - markers::bar_rect_units(0).x0) / markers::kBarWidthUnits;
    const double d = u + q * (1 - u);
    const Vec2 ex = axis * ((s_hi - s_lo) / markers::kBarWidthUnits * q / (d * d));
    const Vec2 e = c - at(x);
    const double det = ex.cross(ey);
    if (!(std::abs(det) > 1e-12)) return {1e9, 1e9};
    return {e.cross(ey) / det, ex.cross(e) / det};
  }
};

BarFrame bar_frame(Vec2 centroid, Vec2 ex, Vec2 ey) {
  BarFrame f;
  f.origin = centroid;
  f.axis = ex * (1.0 / ex.norm());
  f.ey = ey;
  const double half = 0.5 * markers::kBarWidthUnits * ex.norm();
  f.s_lo = -half, f.s_hi = half;
  return f;
}

// The shared q of BarFrame from the dots' positions along their bars, clamped to the largest
// scale change a marker shows between its sides. t = u / (u + q (1 - u)) is linear in q as
// (1 - t) / t = q (1 - u) / u, so the fit is closed-form least squares there, each dot weighted
// by t^4 (dt = -t^2 d((1 - t) / t)) so that it approximates least squares in t.
double fit_bar_projective(
    const std::array<BarFrame, kBarCount>& bars,
    const std::array<std::array<Vec2, markers::kMaxDotsPerBar>, kBarCount>& dots,
    const std::array<int, kBarCount>& counts) {
  double saa = 0, sab = 0;
  for (int i = 0; i < kBarCount; ++i) {
    const BarFrame& f = bars[i];
    for (int j = 0; j < counts[i]; ++j) {
      const double u =
          (markers::dot_center_units(i, counts[i], j).x - markers::bar_rect_units(0).x0) /
          markers::kBarWidthUnits;
      const double t = std::clamp(
          ((dots[i][j] - f.origin).dot(f.axis) - f.s_lo) / (f.s_hi - f.s_lo), 0.02, 0.98);
      const double w = t * t * t * t, a = (1 - u) / u, b = (1 - t) / t;
      saa += w * a * a, sab += w * a * b;
    }
  }
  const double limit = std::sqrt(kMaxBarScaleRatio);
  return saa > 0 ? std::clamp(sab / saa, 1.0 / limit, limit) : 1.0;
}

}  // namespace

struct MarkerDetector::Impl {
  DetectorOptions options;
  LocalThreshold threshold;
  MedianFilter median;
  BitImage binary, decisive, filtered;
  RegionGraph frame_graph;
  // The second pass's own buffers: one crop at a time.
  BitImage crop_binary, crop_decisive, crop_filtered;
  RegionGraph crop_graph;
  MotionDeblur motion_deblur;
  cv::Mat deblurred;
  // The blurs measured in this frame, by window (read_deblurred()).
  struct BlurWindow {
    int x, y;
    std::optional<LinearBlur> blur;
  };
  std::vector<BlurWindow> blur_windows;
  std::vector<DetectedMarker> crop_found;
  std::vector<std::int32_t> accepted_roots, retry_roots;
  std::vector<DetectedMarker> found;
  StageTimes times;
  DetectionStats stats;

  /// Markers of `g` (regions of `image`) into `out`; with `retry`, also the regions worth a
  /// second look (see second_pass()).
  void identify(const RegionGraph& g, const GreyImageView& image, std::vector<DetectedMarker>& out,
                std::vector<std::int32_t>* retry);
  void second_pass(const GreyImageView& image);
  /// Thresholds `box` of the image by its own contrast and reads it, then by the frame's
  /// threshold, then deblurred; markers centred in `inside` that are not known yet join `found`.
  void retry_box(const GreyImageView& image, const PixelBox& box, const PixelBox& inside);
  // The tries of retry_box() on `crop` (the pixels of `box`, or an image of its size made from
  // them); each is true when it added a marker.
  bool read_crop(const BitImage& bits, const GreyImageView& crop, const PixelBox& box,
                 const PixelBox& inside);
  bool read_by_own_contrast(const GreyImageView& crop, int ink, int paper, const PixelBox& box,
                            const PixelBox& inside);
  bool read_by_frame_threshold(const GreyImageView& crop, const PixelBox& box,
                               const PixelBox& inside);
  bool read_deblurred(const GreyImageView& image, const PixelBox& box, const PixelBox& inside);
  /// The counter of the check that failed, or &DetectionStats::accepted.
  int DetectionStats::*evaluate(const RegionGraph& g, const GreyImageView& image, std::int32_t root,
                                const std::array<std::int32_t, kBarCount>& bars,
                                DetectedMarker& out) const;
};

// Topology first (cheap, rejects almost everything), then geometry on the survivors.
void MarkerDetector::Impl::identify(const RegionGraph& g, const GreyImageView& image,
                                    std::vector<DetectedMarker>& out,
                                    std::vector<std::int32_t>* retry) {
  out.clear();
  const auto& regions = g.regions();
  stats.regions += static_cast<int>(regions.size());
  if (retry) accepted_roots.clear(), retry->clear();
  for (std::int32_t id = 0; id < static_cast<std::int32_t>(regions.size()); ++id) {
    const Region& a = regions[id];
    // A blurred marker may have lost dots, bars or the gaps between neighbours: any region that
    // holds a few others and might be one or two markers gets a second look if nothing is read
    // from it.
    if (retry && a.child_count >= 1 &&
        a.area_px * 4 >= static_cast<std::uint32_t>(options.min_marker_area_px))
      retry->push_back(id);
    if (a.child_count != kBarCount) continue;
    std::array<std::int32_t, kBarCount> bars{};
    std::array<int, kBarCount> counts{};
    bool topology_ok = true;
    int i = 0;
    for (std::int32_t b = a.first_child; b != kNoRegion; b = regions[b].next_sibling, ++i) {
      bars[i] = b;
      counts[i] = regions[b].child_count;
      if (counts[i] > markers::kMaxDotsPerBar) topology_ok = false;
      for (std::int32_t c = regions[b].first_child; topology_ok && c != kNoRegion;
           c = regions[c].next_sibling)
        if (regions[c].child_count != 0) topology_ok = false;
      if (!topology_ok) break;
    }
    if (!topology_ok || !markers::id_from_dot_counts(counts) || g.touches_border(id)) continue;
    ++stats.candidates;
    DetectedMarker marker;
    const auto verdict = evaluate(g, image, id, bars, marker);
    ++(stats.*verdict);
    if (verdict == &DetectionStats::accepted) {
      out.push_back(marker);
      if (retry) accepted_roots.push_back(id);
    }
  }
  if (retry) {
    // accepted_roots is in increasing order, as is retry.
    std::vector<std::int32_t>& r = *retry;
    // Not the accepted markers, their bars, nor a region around one (the paper).
    auto accepted = [&](std::int32_t id) {
      return std::binary_search(accepted_roots.begin(), accepted_roots.end(), id);
    };
    r.erase(std::remove_if(r.begin(), r.end(),
                           [&](std::int32_t id) {
                             if (accepted(id) ||
                                 (regions[id].parent != kNoRegion && accepted(regions[id].parent)))
                               return true;
                             for (std::int32_t c = regions[id].first_child; c != kNoRegion;
                                  c = regions[c].next_sibling)
                               if (accepted(c)) return true;
                             return false;
                           }),
            r.end());
  }
}

// The second pass, for regions of the first that might hold a marker but gave none: blur merges
// a marker's dots with each other or with the bars' edges, or opens its gaps, where the frame's
// threshold (the mean of a window several units wide, mostly paper) sits too close to the paper's
// grey. Here each such region's box is thresholded again at the middle between the ink and the
// paper grey measured in the box itself (its 5th and 95th percentiles), which is where a
// symmetric blur puts a printed edge, and read by the same topology and checks; then by the
// further tries of retry_box() (no median; a local mean over two units; the frame's own
// threshold) for foreshortened and defocused markers. Nothing changes for a frame whose markers
// were all read in the first pass.
void MarkerDetector::Impl::second_pass(const GreyImageView& image) {
  auto box_of = [&](std::int32_t id) {
    const RegionShape shape = frame_graph.shape(id);
    return PixelBox{shape.min_x, shape.min_y, shape.max_x - shape.min_x + 1,
                    shape.max_y - shape.min_y + 1};
  };
  auto found_near = [&](const PixelBox& box) {
    const double cx = box.x + 0.5 * box.width, cy = box.y + 0.5 * box.height;
    return std::any_of(found.begin(), found.end(), [&](const DetectedMarker& m) {
      const double size =
          std::hypot(m.bars_px[0].x - m.bars_px[3].x, m.bars_px[0].y - m.bars_px[3].y);
      return std::hypot(m.center_px.x - cx, m.center_px.y - cy) < 0.6 * size;
    });
  };
  for (const std::int32_t id : retry_roots) {
    if (frame_graph.touches_border(id)) continue;
    const Region& region = frame_graph.region(id);
    const PixelBox box = box_of(id);
    const int w = box.width, h = box.height;
    if (w > 6 * h || h > 6 * w) continue;
    if (region.child_count <= kMaxRetryChildren && w <= image.width / 2 && h <= image.height / 2) {
      if (w < 12 || h < 12) continue;
      const int margin = std::max(4, std::max(w, h) / 8);
      retry_box(image, grown(box, margin, image), box);
      continue;
    }
    // Neighbours merged into one region (the gaps between markers closed): each child may be a
    // bar or a marker; a box around it large enough for the whole marker is tried, unless a
    // marker was read there already.
    for (std::int32_t c = region.first_child; c != kNoRegion;
         c = frame_graph.region(c).next_sibling) {
      if (frame_graph.region(c).area_px * 16 <
          static_cast<std::uint32_t>(options.min_marker_area_px))
        continue;
      const PixelBox child = box_of(c);
      const int side = std::max(child.width, child.height);
      if (side < 8 || side > image.width / 4 || found_near(child)) continue;
      retry_box(image, grown(child, side + 4, image), grown(child, side / 2, image));
    }
  }
}

bool MarkerDetector::Impl::read_crop(const BitImage& bits, const GreyImageView& crop,
                                     const PixelBox& box, const PixelBox& inside) {
  crop_graph.build(bits);
  ++stats.second_pass_regions;
  identify(crop_graph, crop, crop_found, nullptr);
  bool any = false;
  for (DetectedMarker m : crop_found) {
    auto shift = [&](Point2& p) { p.x += box.x, p.y += box.y; };
    shift(m.center_px);
    for (Point2& b : m.bars_px)
      shift(b);
    for (int k = 0; k < m.dot_count; ++k)
      shift(m.dot_storage[k].center_px);
    // A marker of this region (not of a neighbour the margin let in), once.
    if (m.center_px.x < inside.x || m.center_px.x >= inside.x + inside.width ||
        m.center_px.y < inside.y || m.center_px.y >= inside.y + inside.height)
      continue;
    const double size =
        (Vec2{m.bars_px[0].x, m.bars_px[0].y} - Vec2{m.bars_px[3].x, m.bars_px[3].y}).norm();
    const bool seen = std::any_of(found.begin(), found.end(), [&](const DetectedMarker& o) {
      return o.id == m.id &&
             std::hypot(o.center_px.x - m.center_px.x, o.center_px.y - m.center_px.y) < 0.5 * size;
    });
    if (seen) continue;
    ++stats.second_pass_accepted;
    found.push_back(m);
    any = true;
  }
  return any;
}

bool MarkerDetector::Impl::read_by_own_contrast(const GreyImageView& crop, int ink, int paper,
                                                const PixelBox& box, const PixelBox& inside) {
  crop_binary.resize(crop.width, crop.height);
  crop_decisive.resize(crop.width, crop.height);
  const int keep = std::max(2, (paper - ink) / 10);
  for (const SecondPassTry& attempt : kSecondPassTries) {
    const int level = ink + static_cast<int>(std::lround(attempt.level * (paper - ink)));
    for (int y = 0; y < crop.height; ++y) {
      const std::uint8_t* row = crop.row(y);
      std::uint64_t* bits = crop_binary.row(y);
      std::uint64_t* sure = crop_decisive.row(y);
      for (int word = 0; word < crop_binary.words_per_row(); ++word) {
        std::uint64_t light = 0, decided = 0;
        const int end = std::min(64, crop.width - 64 * word);
        for (int b = 0; b < end; ++b) {
          const int v = row[64 * word + b];
          light |= std::uint64_t{v > level} << b;
          decided |= std::uint64_t{std::abs(v - level) > keep} << b;
        }
        bits[word] = light, sure[word] = decided;
      }
    }
    if (options.median && attempt.median) {
      median.apply(crop_binary, crop_filtered, &crop_decisive);
      if (read_crop(crop_filtered, crop, box, inside)) return true;
    } else if (read_crop(crop_binary, crop, box, inside)) {
      return true;
    }
  }
  // Then a local mean over about two units of the marker the box holds (its 17 units at most the
  // box's longer side): under defocus of a unit or so a bar's gaps and dots keep a fifth of their
  // contrast, around a level that drifts across the box with the local density of ink, so no
  // single level of the box separates them, while a window of one period of the bar pattern does.
  const int radius =
      std::max(2, static_cast<int>(std::lround(std::max(inside.width, inside.height) /
                                               markers::kMarkerHeightUnits)));
  threshold.apply(crop, radius, 0.0, options.threshold.flat_offset, crop_binary, &crop_decisive,
                  keep);
  if (options.median) {
    median.apply(crop_binary, crop_filtered, &crop_decisive);
    if (read_crop(crop_filtered, crop, box, inside)) return true;
  }
  return read_crop(crop_binary, crop, box, inside);
}

bool MarkerDetector::Impl::read_by_frame_threshold(const GreyImageView& crop, const PixelBox& box,
                                                   const PixelBox& inside) {
  crop_binary.resize(crop.width, crop.height);
  for (int y = 0; y < crop.height; ++y) {
    std::uint64_t* bits = crop_binary.row(y);
    for (int word = 0; word < crop_binary.words_per_row(); ++word) {
      std::uint64_t light = 0;
      const int end = std::min(64, crop.width - 64 * word);
      for (int b = 0; b < end; ++b)
        light |= std::uint64_t{binary.get(box.x + 64 * word + b, box.y + y)} << b;
      bits[word] = light;
    }
  }
  return read_crop(crop_binary, crop, box, inside);
}

bool MarkerDetector::Impl::read_deblurred(const GreyImageView& image, const PixelBox& box,
                                          const PixelBox& inside) {
  // The blur is measured on a square of fixed size about the box, whatever the box's size (one
  // cost per box): a box of one small marker alone holds too few of the spectrum's samples to
  // place the notch, and the pixels around it moved alike. The square's corner is snapped to a
  // grid of a quarter of its side, so that the many overlapping boxes of a hard frame (a region,
  // its children, its neighbours) share one measurement.
  const int side = std::min({kBlurWindowPx, image.width, image.height});
  const int step = side / 4;
  auto snapped = [&](int centre, int size) {
    return std::clamp((centre - side / 2 + step / 2) / step * step, 0, size - side);
  };
  const int wx = snapped(box.x + box.width / 2, image.width);
  const int wy = snapped(box.y + box.height / 2, image.height);
  auto known = std::find_if(blur_windows.begin(), blur_windows.end(),
                            [&](const BlurWindow& w) { return w.x == wx && w.y == wy; });
  if (known == blur_windows.end()) {
    if (static_cast<int>(blur_windows.size()) >= options.max_blur_windows) return false;
    blur_windows.push_back(
        {wx, wy, motion_deblur.estimate({image.row(wy) + wx, side, side, image.stride})});
    known = blur_windows.end() - 1;
  }
  const std::optional<LinearBlur> blur = known->blur;
  if (!blur) return false;
  ++stats.deblurred_regions;
  // Deconvolved with the frame's pixels around the box, as far as the blur reaches twice, so
  // that the ringing where the image ends (extended by its edge pixels, unlike the scene) falls
  // outside the box: on a back face it would join the white markers to the box's edge.
  const PixelBox wide = grown(box, 2 * static_cast<int>(std::ceil(blur->length_px())) + 4, image);
  motion_deblur.deblur({image.row(wide.y) + wide.x, wide.width, wide.height, image.stride}, *blur,
                       kDeblurNoiseToSignal, deblurred);
  const GreyImageView sharper{deblurred.ptr(box.y - wide.y) + (box.x - wide.x), box.width,
                              box.height, static_cast<std::ptrdiff_t>(deblurred.step)};
  const auto [ink, paper] = ink_and_paper(sharper);
  const bool any = paper - ink >= 2 * options.min_contrast &&
                   read_by_own_contrast(sharper, ink, paper, box, inside);
  stats.deblurred_accepted += any;
  return any;
}

void MarkerDetector::Impl::retry_box(const GreyImageView& image, const PixelBox& box,
                                     const PixelBox& inside) {
  const GreyImageView crop{image.row(box.y) + box.x, box.width, box.height, image.stride};
  // A box without a marker's contrast is not tried at all.
  const auto [ink, paper] = ink_and_paper(crop);
  if (paper - ink < 2 * options.min_contrast) return;
  if (read_by_own_contrast(crop, ink, paper, box, inside)) return;
  // The frame's own threshold without the median.
  if (options.median && read_by_frame_threshold(crop, box, inside)) return;
  read_deblurred(image, box, inside);
}

int DetectionStats::*MarkerDetector::Impl::evaluate(
    const RegionGraph& graph, const GreyImageView& image, std::int32_t root,
    const std::array<std::int32_t, kBarCount>& bar_ids, DetectedMarker& out) const {
  using S = DetectionStats;
  const Region& a = graph.region(root);
  const Face face = a.light ? Face::kBack : Face::kFront;

  // Filled moments of each bar (the bar with its dots), and the whole marker's filled area.
  std::array<Moments, kBarCount> bar_moments;
  double filled_area = a.area_px;
  for (int i = 0; i < kBarCount; ++i) {
    bar_moments[i] = region_moments(graph, bar_ids[i]);
    for (std::int32_t c = graph.region(bar_ids[i]).first_child; c != kNoRegion;
         c = graph.region(c).next_sibling)
      bar_moments[i].add(region_moments(graph, c));
    filled_area += bar_moments[i].n;
  }
  if (filled_area < options.min_marker_area_px) return &S::too_small;

  // Geometric order: the two bars furthest apart are B0 and B3, B0 the one with fewer dots.
  std::array<Vec2, kBarCount> centers;
  for (int i = 0; i < kBarCount; ++i)
    centers[i] = bar_moments[i].centroid();
  int end0 = 0, end3 = 1;
  double widest = -1;
  for (int p = 0; p < kBarCount; ++p)
    for (int q = p + 1; q < kBarCount; ++q)
      if (const double d = (centers[p] - centers[q]).norm(); d > widest) {
        widest = d, end0 = p, end3 = q;
      }
  auto dots_of = [&](int k) { return static_cast<int>(graph.region(bar_ids[k]).child_count); };
  if (dots_of(end0) == dots_of(end3)) return &S::bar_order;
  if (dots_of(end0) > dots_of(end3)) std::swap(end0, end3);
  std::array<int, kBarCount> order{end0, -1, -1, end3};
  for (int k = 0; k < kBarCount; ++k)
    if (k != end0 && k != end3) (order[1] < 0 ? order[1] : order[2]) = k;
  if ((centers[order[2]] - centers[end0]).norm() < (centers[order[1]] - centers[end0]).norm())
    std::swap(order[1], order[2]);
  // Printed bars carry non-decreasing dot counts from top to bottom.
  for (int i = 1; i < kBarCount; ++i)
    if (dots_of(order[i]) < dots_of(order[i - 1])) return &S::bar_order;

  std::array<Vec2, kBarCount> b;
  for (int i = 0; i < kBarCount; ++i)
    b[i] = centers[order[i]];

  // Local affine frame: ey per unit of marker y from the bar centres; ex from the bars' shape, an
  // 11 x 3 unit rectangle whose covariance is (121/12) ex ex^T + (9/12) ey ey^T.
  const Vec2 ey = (b[3] - b[0]) * (1.0 / 12.0);
  const double unit_y = ey.norm();
  if (unit_y < 0.5) return &S::bar_spacing;
  // The bar centres of a plane marker under perspective, or of a gently curved one, are not at
  // equal steps on a straight line. Along the axis, a smooth distortion is a quadratic in the bar
  // index to within the third difference (zero for a quadratic, a fraction of a unit for
  // perspective); across it, a bend puts both middle bars to the same side by about the same
  // amount (an arc), while a region that merely happens to nest four regions does neither.
  {
    const Vec2 axis = ey * (1.0 / unit_y), across{-axis.y, axis.x};
    std::array<double, kBarCount> s_units{}, a_units{};
    for (int i = 0; i < kBarCount; ++i) {
      s_units[i] = (b[i] - b[0]).dot(axis) / unit_y;
      a_units[i] = (b[i] - b[0]).dot(across) / unit_y;
    }
    const double second_a = s_units[2] - 2 * s_units[1] + s_units[0];
    const double second_b = s_units[3] - 2 * s_units[2] + s_units[1];
    if (std::abs(second_b - second_a) > kMaxBarThirdDifference ||
        std::abs(second_a) > kMaxBarSecondDifference ||
        std::abs(second_b) > kMaxBarSecondDifference)
      return &S::bar_spacing;
    if (std::abs(a_units[1] - a_units[2]) > kMaxBarAcrossAsymmetry ||
        std::abs(a_units[1]) > kMaxBarSagitta || std::abs(a_units[2]) > kMaxBarSagitta)
      return &S::bar_spacing;
  }
  Sym2 mean_cov;
  for (const Moments& m : bar_moments)
    mean_cov = mean_cov + m.covariance() * 0.25;
  const Eigen2 residual = eigen(mean_cov - Sym2::outer(ey) * 0.75);
  if (residual.max_value <= 0 || residual.min_value > 0.3 * residual.max_value)
    return &S::bar_shape;
  Vec2 ex = residual.max_vector * std::sqrt(residual.max_value * 12.0 / 121.0);
  const Vec2 v = b[0] - b[3];
  const Vec2 v_perp{-v.y, v.x};
  const double side = face == Face::kFront ? 1.0 : -1.0;  // markers.md: -v_perp on the back
  if (ex.dot(v_perp) * side < 0) ex = ex * -1.0;
  const double unit_area = std::abs(ex.cross(ey));
  const double unit = std::sqrt(unit_area);
  const double aspect = ex.norm() / unit_y;
  if (aspect < 0.2 || aspect > 5.0) return &S::bar_shape;
  if (std::abs(ex.dot(ey)) > 0.9 * ex.norm() * unit_y) return &S::bar_shape;

  // Sizes and shapes against the model.
  constexpr double kMarkerArea = markers::kMarkerWidthUnits * markers::kMarkerHeightUnits;
  constexpr double kBarArea = markers::kBarWidthUnits * markers::kBarHeightUnits;
  const double marker_ratio = filled_area / (kMarkerArea * unit_area);
  if (marker_ratio < 0.5 || marker_ratio > 1.6) return &S::marker_size;
  const Sym2 bar_model = Sym2::outer(ex) * (121.0 / 12.0) + Sym2::outer(ey) * 0.75;
  for (const Moments& m : bar_moments) {
    const double ratio = m.n / (kBarArea * unit_area);
    if (ratio < 0.4 || ratio > 1.8) return &S::marker_size;
    if ((m.covariance() - bar_model).frobenius() > 0.5 * bar_model.frobenius())
      return &S::bar_shape;
  }

  // Centre: projective along the bar axis, mean offset across it.
  const Vec2 axis = ey * (1.0 / unit_y), across{-axis.y, axis.x};
  std::array<double, kBarCount> along{};
  double mean_across = 0;
  for (int i = 0; i < kBarCount; ++i) {
    along[i] = (b[i] - b[0]).dot(axis);
    mean_across += 0.25 * (b[i] - b[0]).dot(across);
  }
  const Vec2 center = b[0] + axis * projective_center_offset(along) + across * mean_across;

  // Contrast between the marker body and its bars, in the direction the face implies.
  const double body_grey = region_mean_grey(graph, root, image, 12);
  double bar_grey = 0;
  for (int i = 0; i < kBarCount; ++i)
    bar_grey += 0.25 * region_mean_grey(graph, bar_ids[i], image, 4);
  if ((bar_grey - body_grey) * side < options.min_contrast) return &S::low_contrast;

  // Each bar's own frame: its step to the neighbouring bars (ey_i) and its long axis from its own
  // shape (ex_i), so that a marker whose scale changes from bar to bar (strong foreshortening,
  // perspective, a bend across the bars) is measured in the units where each dot lies, not in
  // the marker's mean frame. A bar whose shape does not give an axis keeps the mean one.
  std::array<Vec2, kBarCount> bar_ex, bar_ey;
  for (int i = 0; i < kBarCount; ++i) {
    bar_ey[i] = i == 0               ? (b[1] - b[0]) * 0.25
                : i == kBarCount - 1 ? (b[3] - b[2]) * 0.25
                                     : (b[i + 1] - b[i - 1]) * 0.125;
    const Eigen2 own = eigen(bar_moments[order[i]].covariance() - Sym2::outer(bar_ey[i]) * 0.75);
    bar_ex[i] = ex;
    if (own.max_value <= 0 || own.min_value > 0.3 * own.max_value) continue;
    Vec2 e = own.max_vector * std::sqrt(own.max_value * 12.0 / 121.0);
    if (e.dot(ex) < 0) e = e * -1.0;
    if (std::abs(e.cross(bar_ey[i])) > 0.25 * unit_area) bar_ex[i] = e;
  }

  // Dots: order each bar's dots along v_perp (front) or -v_perp (back) and refine their centres.
  std::array<BarFrame, kBarCount> bars;
  std::array<std::array<Vec2, markers::kMaxDotsPerBar>, kBarCount> refined{};
  std::array<int, kBarCount> n_of{};
  for (int i = 0; i < kBarCount; ++i) {
    const std::int32_t bar = bar_ids[order[i]];
    const int n = graph.region(bar).child_count;
    n_of[i] = n;
    std::array<std::pair<double, int>, markers::kMaxDotsPerBar> sorted{};
    std::array<Vec2, markers::kMaxDotsPerBar> dot_centroids{};
    std::array<std::int32_t, markers::kMaxDotsPerBar> dot_ids{};
    int k = 0;
    for (std::int32_t c = graph.region(bar).first_child; c != kNoRegion;
         c = graph.region(c).next_sibling, ++k) {
      const RegionShape dot = graph.shape(c);
      dot_centroids[k] = {dot.centroid_x, dot.centroid_y};
      dot_ids[k] = c;
      sorted[k] = {dot_centroids[k].dot(v_perp) * side, k};
    }
    // Insertion sort: at most five dots.
    for (int p = 1; p < n; ++p)
      for (int q = p; q > 0 && sorted[q].first < sorted[q - 1].first; --q)
        std::swap(sorted[q], sorted[q - 1]);
    for (int j = 0; j < n; ++j) {
      const int slot = sorted[j].second;
      const double dot_ratio = graph.region(dot_ids[slot]).area_px / unit_area;
      if (dot_ratio < 0.05 || dot_ratio > 3.0) return &S::marker_size;
      refined[i][j] = refined_dot_center(image, dot_centroids[slot], ex, ey, side, bar_grey);
    }
    bars[i] = bar_frame(b[i], bar_ex[i], bar_ey[i]);
  }
  // The dots' places along the bars: each bar's own ends (local x = 1 and 12) and one
  // projective scale change along the bars shared by the whole marker (see BarFrame).
  const double q = fit_bar_projective(bars, refined, n_of);
  out.dot_count = 0;
  double squared_residuals = 0;
  for (int i = 0; i < kBarCount; ++i) {
    bars[i].q = q;
    for (int j = 0; j < n_of[i]; ++j) {
      // Residual in marker units along the bar's own axes at the dot, so that foreshortening
      // does not shrink an error across the tilt: a merged or missing dot is off by a whole unit.
      const double r =
          bars[i].residual_units(refined[i][j], markers::dot_center_units(i, n_of[i], j).x).norm();
      if (r > 1.6 * options.max_dot_residual) return &S::dot_place;
      squared_residuals += r * r;
      out.dot_storage[out.dot_count++] = {i, j, to_point(refined[i][j])};
    }
  }
  const double rms = std::sqrt(squared_residuals / out.dot_count);
  if (rms > options.max_dot_residual) return &S::dot_place;

  // The places the code leaves empty must look empty. Blur can join a dot to the bar's edge or
  // two dots into one, and where that happens in several bars at once (an even number of dots
  // lost) the topology reads another valid code, most often one with nearly empty bars such as
  // (0,0,0,1): the lost dots are still darker than the bar there. Every dot place of the
  // layout (markers.md: left x 2, 4, 6, 8, 10) is at least 1.5 units from the edge of any dot
  // of another count, so the grey on a short line across an empty place sees no printed dot.
  {
    auto darkness = [&](Vec2 p) {
      double sum = 0;
      for (const double t : {-0.25, 0.0, 0.25}) {
        const double g = grey_at(image, p + ex * t);
        if (g < 0) return 0.0;
        sum += g;
      }
      return side * (bar_grey - sum / 3);
    };
    // An empty place: the darkest of five points along the bar within half a unit, which allows
    // for the frame's error where blur has shortened the bars.
    auto darkest = [&](const BarFrame& bar, double x) {
      double most = -1e9;
      for (const double t : {-0.5, -0.25, 0.0, 0.25, 0.5}) {
        const double g = grey_at(image, bar.at(x + t));
        if (g < 0) return 1e9;
        most = std::max(most, side * (bar_grey - g));
      }
      return most;
    };
    double dot_darkness = 0;
    for (int k = 0; k < out.dot_count; ++k)
      dot_darkness +=
          darkness(Vec2{out.dot_storage[k].center_px.x, out.dot_storage[k].center_px.y});
    dot_darkness /= out.dot_count;
    for (int i = 0; i < kBarCount; ++i) {
      const int n = dots_of(order[i]);
      for (int slot = 0; slot < markers::kMaxDotsPerBar; ++slot) {
        const double x = markers::dot_center_units(i, markers::kMaxDotsPerBar, slot).x;
        bool used = false;
        for (int j = 0; j < n; ++j)
          used = used || std::abs(markers::dot_center_units(i, n, j).x - x) < 0.1;
        if (!used && darkest(bars[i], x) > kMaxEmptyPlaceDarkness * dot_darkness)
          return &S::dot_slots;
      }
    }
  }

  // The centre from the homography of the refined dots where they span the plane; the bar-based
  // estimate otherwise (all dots on the axis).
  std::array<int, kBarCount> counts{};
  for (int i = 0; i < kBarCount; ++i)
    counts[i] = dots_of(order[i]);
  const Vec2 refined_center = dot_homography_center(out, counts, center, unit).value_or(center);

  out.code = MarkerCode{counts};
  out.id = markers::marker_id(out.code);
  out.face = face;
  out.center_px = to_point(refined_center);
  for (int i = 0; i < kBarCount; ++i)
    out.bars_px[i] = to_point(b[i]);
  out.quality = std::clamp(1.0 - rms / options.max_dot_residual, 0.0, 1.0);
  return &S::accepted;
}

MarkerDetector::MarkerDetector(DetectorOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
}
MarkerDetector::~MarkerDetector() = default;
MarkerDetector::MarkerDetector(MarkerDetector&&) noexcept = default;
MarkerDetector& MarkerDetector::operator=(MarkerDetector&&) noexcept = default;

std::span<const DetectedMarker> MarkerDetector::detect(const GreyImageView& image) {
  if (image.empty()) throw std::invalid_argument("MarkerDetector: empty image");
  Impl& d = *impl_;
  const auto start = Clock::now();
  const int radius = d.options.threshold.radius_px > 0
                         ? d.options.threshold.radius_px
                         : auto_threshold_radius(image.width, image.height);
  d.threshold.apply(image, radius, d.options.threshold.offset, d.options.threshold.flat_offset,
                    d.binary, &d.decisive, d.options.median_keep_margin);
  const auto t1 = Clock::now();
  d.times.threshold_ms = std::chrono::duration<double, std::milli>(t1 - start).count();
  const BitImage* binary = &d.binary;
  if (d.options.median) {
    d.median.apply(d.binary, d.filtered, &d.decisive);
    binary = &d.filtered;
  }
  const auto t2 = Clock::now();
  d.times.median_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
  d.frame_graph.build(*binary);
  const auto t3 = Clock::now();
  d.times.regions_ms = std::chrono::duration<double, std::milli>(t3 - t2).count();
  d.stats = {};
  d.blur_windows.clear();
  d.identify(d.frame_graph, image, d.found, &d.retry_roots);
  d.second_pass(image);
  d.times.identify_ms = ms_since(t3);
  d.times.total_ms = ms_since(start);
  return d.found;
}

const StageTimes& MarkerDetector::last_times() const {
  return impl_->times;
}
const DetectionStats& MarkerDetector::last_stats() const {
  return impl_->stats;
}
const DetectorOptions& MarkerDetector::options() const {
  return impl_->options;
}

std::size_t MarkerDetector::working_memory_bytes() const {
  const Impl& d = *impl_;
  return d.threshold.capacity_bytes() + d.median.capacity_bytes() + d.binary.capacity_bytes() +
         d.decisive.capacity_bytes() + d.filtered.capacity_bytes() +
         d.frame_graph.capacity_bytes() + d.crop_binary.capacity_bytes() +
         d.crop_decisive.capacity_bytes() + d.crop_filtered.capacity_bytes() +
         d.crop_graph.capacity_bytes() + d.motion_deblur.capacity_bytes() +
         d.deblurred.total() * d.deblurred.elemSize() +
         (d.found.capacity() + d.crop_found.capacity()) * sizeof(DetectedMarker) +
         (d.accepted_roots.capacity() + d.retry_roots.capacity()) * sizeof(std::int32_t) +
         d.blur_windows.capacity() * sizeof(Impl::BlurWindow);
}

}  // namespace papertrack::vision
