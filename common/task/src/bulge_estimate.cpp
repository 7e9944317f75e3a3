#include "papertrack/task/bulge_estimate.hpp"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace papertrack::task {
namespace {

// One edge's samples: paper y along the edge, world point.
struct EdgePoint {
  double t_mm;
  Eigen::Vector3d world_m;
};

// x, y, z of the world point as polynomials of u = (t - mid) / half, u in [-1, 1] over the
// samples (normalised so that the Vandermonde matrix stays well conditioned).
struct EdgeCurve {
  double mid_mm = 0.0, half_mm = 1.0;
  Eigen::MatrixXd coefficients;  // (order + 1) x 3

  Eigen::Vector3d at(double t_mm) const {
    const double u = (t_mm - mid_mm) / half_mm;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    double power = 1.0;
    for (Eigen::Index k = 0; k < coefficients.rows(); ++k) {
      p += power * coefficients.row(k).transpose();
      power *= u;
    }
    return p;
  }
};

bool finite(const SheetSample& s) {
  return s.paper_mm.allFinite() && s.world_m.allFinite();
}

// Fits the edge; writes everything but paper_x_mm. False (with reason) when it cannot.
bool fit_edge(std::vector<EdgePoint> points, const BulgeParams& params, EdgeFit& fit,
              std::string& reason) {
  if (static_cast<int>(points.size()) < params.min_samples_per_edge) {
    fit.samples = static_cast<int>(points.size());
    reason = "edge x=" + std::to_string(static_cast<int>(std::lround(fit.paper_x_mm))) +
             " mm: " + std::to_string(fit.samples) + " samples, need " +
             std::to_string(params.min_samples_per_edge);
    return false;
  }
  // The base: the lowest sample of the whole edge (the flat part on the table), not the curve,
  // whose wiggles between samples would make a bulge look taller than it is.
  fit.base_height_m = std::numeric_limits<double>::infinity();
  for (const EdgePoint& p : points)
    fit.base_height_m = std::min(fit.base_height_m, p.world_m.z());
  if (params.fit_half_window_mm > 0.0) {
    const auto highest = std::max_element(
        points.begin(), points.end(),
        [](const EdgePoint& a, const EdgePoint& b) { return a.world_m.z() < b.world_m.z(); });
    const double centre_mm = highest->t_mm;
    std::erase_if(points, [&](const EdgePoint& p) {
      return std::abs(p.t_mm - centre_mm) > params.fit_half_window_mm;
    });
    if (static_cast<int>(points.size()) < params.min_samples_per_edge) {
      reason = "edge x=" + std::to_string(static_cast<int>(std::lround(fit.paper_x_mm))) +
               " mm: " + std::to_string(points.size()) + " samples in the fit window, need " +
               std::to_string(params.min_samples_per_edge);
      return false;
    }
  }
  std::sort(points.begin(), points.end(),
            [](const EdgePoint& a, const EdgePoint& b) { return a.t_mm < b.t_mm; });
  const double t_min = points.front().t_mm, t_max = points.back().t_mm;
  if (t_max - t_min < 1.0) {
    reason = "edge x=" + std::to_string(static_cast<int>(std::lround(fit.paper_x_mm))) +
             " mm: samples span less than 1 mm along the edge";
    return false;
  }
  fit.samples = static_cast<int>(points.size());
  fit.order = std::min(params.polynomial_order, fit.samples - 1);
  EdgeCurve curve;
  curve.mid_mm = 0.5 * (t_min + t_max);
  curve.half_mm = 0.5 * (t_max - t_min);
  const Eigen::Index n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd a(n, fit.order + 1);
  Eigen::MatrixXd b(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = (points[static_cast<std::size_t>(i)].t_mm - curve.mid_mm) / curve.half_mm;
    double power = 1.0;
    for (int k = 0; k <= fit.order; ++k) {
      a(i, k) = power;
      power *= u;
    }
    b.row(i) = points[static_cast<std::size_t>(i)].world_m.transpose();
  }
  curve.coefficients = a.colPivHouseholderQr().solve(b);
  const Eigen::MatrixXd residual = a * curve.coefficients - b;
  fit.residual_rms_m = std::sqrt(residual.squaredNorm() / static_cast<double>(n));

  // The peak: the highest of a 0.5 mm scan over the samples' range, refined by golden section
  // within one step either side (a polynomial of order <= 4 has at most two maxima; the scan
  // finds the global one, the refinement its place to well below a micrometre).
  const int steps = std::max(2, static_cast<int>(std::ceil((t_max - t_min) / 0.5)));
  double best_t = t_min, best_z = -std::numeric_limits<double>::infinity();
  for (int i = 0; i <= steps; ++i) {
    const double t = t_min + (t_max - t_min) * i / steps;
    const double z = curve.at(t).z();
    if (z > best_z) best_z = z, best_t = t;
  }
  const double step = (t_max - t_min) / steps;
  double lo = std::max(t_min, best_t - step), hi = std::min(t_max, best_t + step);
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < 40; ++i) {
    const double m1 = hi - golden * (hi - lo), m2 = lo + golden * (hi - lo);
    if (curve.at(m1).z() < curve.at(m2).z())
      lo = m1;
    else
      hi = m2;
  }
  fit.peak_paper_y_mm = 0.5 * (lo + hi);
  fit.peak_world_m = curve.at(fit.peak_paper_y_mm);
  fit.peak_height_m = fit.peak_world_m.z();
  if (!fit.peak_world_m.allFinite() || !std::isfinite(fit.residual_rms_m)) {
    reason = "edge fit is not finite";
    return false;
  }
  return true;
}

}  // namespace

BulgeEstimate estimate_bulge(std::span<const SheetSample> samples, const BulgeParams& params) {
  if (params.polynomial_order < 2)
    throw std::invalid_argument("estimate_bulge: polynomial_order must be >= 2");
  if (!(params.fit_half_window_mm >= 0.0))
    throw std::invalid_argument("estimate_bulge: fit_half_window_mm must be >= 0");
  if (!(params.edge_band_mm > 0.0))
    throw std::invalid_argument("estimate_bulge: edge_band_mm must be > 0");
  if (params.min_samples_per_edge < 3)
    throw std::invalid_argument("estimate_bulge: min_samples_per_edge must be >= 3");

  BulgeEstimate estimate;
  double x_min = std::numeric_limits<double>::infinity();
  double x_max = -std::numeric_limits<double>::infinity();
  for (const SheetSample& s : samples) {
    if (!finite(s) || (params.trusted_only && !s.trusted)) continue;
    x_min = std::min(x_min, s.paper_mm.x());
    x_max = std::max(x_max, s.paper_mm.x());
  }
  if (!(x_max - x_min > 2.0 * params.edge_band_mm)) {
    estimate.reason = "no two long edges among the samples";
    return estimate;
  }
  std::array<std::vector<EdgePoint>, 2> edge_points;
  std::array<double, 2> x_sum{0.0, 0.0};
  for (const SheetSample& s : samples) {
    if (!finite(s) || (params.trusted_only && !s.trusted)) continue;
    const double x = s.paper_mm.x();
    const int edge = x <= x_min + params.edge_band_mm   ? 0
                     : x >= x_max - params.edge_band_mm ? 1
                                                        : -1;
    if (edge < 0) continue;
    edge_points[edge].push_back({s.paper_mm.y(), s.world_m});
    x_sum[edge] += x;
  }
  for (int e = 0; e < 2; ++e) {
    EdgeFit& fit = estimate.edges[e];
    fit.paper_x_mm = edge_points[e].empty() ? (e == 0 ? x_min : x_max)
                                            : x_sum[e] / static_cast<double>(edge_points[e].size());
    if (!fit_edge(edge_points[e], params, fit, estimate.reason)) return estimate;
  }

  const EdgeFit& low = estimate.edges[0];
  const EdgeFit& high = estimate.edges[1];
  const Eigen::Vector3d across = high.peak_world_m - low.peak_world_m;
  const double span_mm = high.paper_x_mm - low.paper_x_mm;
  if (across.norm() < 1e-6) {
    estimate.reason = "the two peaks coincide";
    return estimate;
  }
  // The ridge is straight across the sheet between the peaks; beyond them, out to the paper's
  // edges, it is extended along the same line in proportion to paper x.
  const Eigen::Vector3d per_mm = across / span_mm;
  estimate.grasp_points_m[0] =
      low.peak_world_m + per_mm * (params.paper_edge_low_x_mm - low.paper_x_mm);
  estimate.grasp_points_m[1] =
      high.peak_world_m + per_mm * (params.paper_edge_high_x_mm - high.paper_x_mm);
  estimate.ridge_direction = across.normalized();
  estimate.bulge_height_m = std::max(0.0, std::min(low.peak_height_m - low.base_height_m,
                                                   high.peak_height_m - high.base_height_m));
  const double n_low = low.samples, n_high = high.samples;
  estimate.residual_rms_m = std::sqrt((low.residual_rms_m * low.residual_rms_m * n_low +
                                       high.residual_rms_m * high.residual_rms_m * n_high) /
                                      (n_low + n_high));
  estimate.valid = true;
  return estimate;
}

RidgeSpan ridge_span(std::span<const SheetSample> samples, const Eigen::Vector3d& centre_m,
                     const Eigen::Vector3d& across, double height_m, double band_m,
                     double reach_m) {
  RidgeSpan span;
  Eigen::Vector3d a = across;
  a.z() = 0.0;
  if (a.norm() < 1e-9) return span;
  a.normalize();
  const Eigen::Vector3d along = Eigen::Vector3d::UnitZ().cross(a);
  span.low_m = std::numeric_limits<double>::infinity();
  span.high_m = -std::numeric_limits<double>::infinity();
  for (const SheetSample& sample : samples) {
    const Eigen::Vector3d d = sample.world_m - centre_m;
    if (!d.allFinite() || std::abs(d.dot(along)) > band_m) continue;
    const double s = d.dot(a);
    if (std::abs(s) > reach_m) continue;
    ++span.samples;
    if (sample.world_m.z() < height_m) continue;
    span.valid = true;
    span.low_m = std::min(span.low_m, s);
    span.high_m = std::max(span.high_m, s);
  }
  if (!span.valid) span.low_m = span.high_m = 0.0;
  return span;
}

}  // namespace papertrack::task
