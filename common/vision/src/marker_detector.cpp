#include "papertrack/vision/marker_detector.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "papertrack/vision/local_threshold.hpp"
#include "papertrack/vision/median_filter.hpp"
#include "papertrack/vision/region_graph.hpp"

namespace papertrack::vision {
namespace {

using markers::kBarCount;

// Bar-spacing limits, in marker units (see evaluate()).
constexpr double kMaxBarThirdDifference = 1.0;
constexpr double kMaxBarSecondDifference = 1.5;
constexpr double kMaxBarAcrossAsymmetry = 0.6;
constexpr double kMaxBarSagitta = 1.2;
using Clock = std::chrono::steady_clock;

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

}  // namespace

struct MarkerDetector::Impl {
  DetectorOptions options;
  LocalThreshold threshold;
  MedianFilter median;
  BitImage binary, decisive, filtered;
  RegionGraph graph;
  std::vector<DetectedMarker> found;
  StageTimes times;
  DetectionStats stats;

  void identify(const GreyImageView& image);
  /// The counter of the check that failed, or &DetectionStats::accepted.
  int DetectionStats::*evaluate(const GreyImageView& image, std::int32_t root,
                                const std::array<std::int32_t, kBarCount>& bars,
                                DetectedMarker& out) const;
};

// Topology first (cheap, rejects almost everything), then geometry on the survivors.
void MarkerDetector::Impl::identify(const GreyImageView& image) {
  found.clear();
  const auto& regions = graph.regions();
  stats = {};
  stats.regions = static_cast<int>(regions.size());
  for (std::int32_t id = 0; id < static_cast<std::int32_t>(regions.size()); ++id) {
    const Region& a = regions[id];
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
    if (!topology_ok || !markers::id_from_dot_counts(counts) || graph.touches_border(id)) continue;
    ++stats.candidates;
    DetectedMarker marker;
    const auto verdict = evaluate(image, id, bars, marker);
    ++(stats.*verdict);
    if (verdict == &DetectionStats::accepted) found.push_back(marker);
  }
}

int DetectionStats::*MarkerDetector::Impl::evaluate(
    const GreyImageView& image, std::int32_t root,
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

  // Dots: order each bar's dots along v_perp (front) or -v_perp (back), refine their centres and
  // check each against the place the marker's geometry predicts.
  out.dot_count = 0;
  double squared_residuals = 0;
  for (int i = 0; i < kBarCount; ++i) {
    const std::int32_t bar = bar_ids[order[i]];
    const int n = graph.region(bar).child_count;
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
      const Vec2 binary_center = dot_centroids[slot];
      const Vec2 c = refined_dot_center(image, binary_center, ex, ey, side, bar_grey);
      const Vec2 predicted = b[i] + ex * (markers::dot_center_units(i, n, j).x - 6.5);
      // Residual in marker units along the marker's own axes, so that foreshortening does not
      // shrink an error across the tilt: a merged or missing dot is off by a whole unit.
      const Vec2 e = c - predicted;
      const double r = Vec2{e.cross(ey), ex.cross(e)}.norm() / unit_area;
      if (r > 1.6 * options.max_dot_residual) return &S::dot_place;
      squared_residuals += r * r;
      out.dot_storage[out.dot_count++] = {i, j, to_point(c)};
    }
  }
  const double rms = std::sqrt(squared_residuals / out.dot_count);
  if (rms > options.max_dot_residual) return &S::dot_place;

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
  d.graph.build(*binary);
  const auto t3 = Clock::now();
  d.times.regions_ms = std::chrono::duration<double, std::milli>(t3 - t2).count();
  d.identify(image);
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
         d.decisive.capacity_bytes() + d.filtered.capacity_bytes() + d.graph.capacity_bytes() +
         d.found.capacity() * sizeof(DetectedMarker);
}

}  // namespace papertrack::vision
