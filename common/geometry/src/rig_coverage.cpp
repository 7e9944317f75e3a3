#include "papertrack/geometry/rig_coverage.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <utility>

#include "papertrack/stats/percentile.hpp"

namespace papertrack::geometry {
namespace {

constexpr int kEdgeSamples = 16;  // per sheet edge: distortion bends straight edges

// Uniform in [0, 1) from mt19937's standardised 32-bit output (std::uniform_real_distribution
// differs between standard libraries).
double unit_uniform(std::mt19937& rng) {
  return static_cast<double>(rng()) / 4294967296.0;
}

}  // namespace

Eigen::Vector3d sheet_point_world(const FlatSheet& sheet, const TablePlacement& placement,
                                  double sx_m, double sy_m) {
  // Face up: sheet x along world x, sheet y along world -y (sheet z, out of the back, is -z).
  const double dx = sx_m - sheet.width_m / 2;
  const double dy = -(sy_m - sheet.height_m / 2);
  const double c = std::cos(placement.yaw_rad), s = std::sin(placement.yaw_rad);
  return {placement.x_m + c * dx - s * dy, placement.y_m + s * dx + c * dy, 0.0};
}

Eigen::Vector2d sheet_half_extent_m(const FlatSheet& sheet, double yaw_rad) {
  const double c = std::abs(std::cos(yaw_rad)), s = std::abs(std::sin(yaw_rad));
  return {(c * sheet.width_m + s * sheet.height_m) / 2,
          (s * sheet.width_m + c * sheet.height_m) / 2};
}

std::vector<SheetView> view_sheet(const CameraRig& rig, const FlatSheet& sheet,
                                  const TablePlacement& placement, double margin_px) {
  std::vector<Eigen::Vector3d> outline;
  const double w = sheet.width_m, h = sheet.height_m;
  for (int i = 0; i < kEdgeSamples; ++i) {
    const double t = static_cast<double>(i) / kEdgeSamples;
    outline.push_back(sheet_point_world(sheet, placement, t * w, 0));
    outline.push_back(sheet_point_world(sheet, placement, w, t * h));
    outline.push_back(sheet_point_world(sheet, placement, (1 - t) * w, h));
    outline.push_back(sheet_point_world(sheet, placement, 0, (1 - t) * h));
  }

  std::vector<SheetView> views;
  for (std::size_t c = 0; c < rig.size(); ++c) {
    const PinholeCamera& camera = rig[c];
    SheetView view;
    view.camera_index = c;
    view.full = std::all_of(outline.begin(), outline.end(),
                            [&](const Eigen::Vector3d& p) { return camera.sees(p, margin_px); });
    if (view.full) {
      auto pixel = [&](double sx, double sy) {
        return *camera.project(sheet_point_world(sheet, placement, sx, sy));
      };
      for (const FlatSheet::Mark& m : sheet.marks) {
        const double left = (pixel(m.x0_m, m.y0_m) - pixel(m.x0_m, m.y1_m)).norm();
        const double right = (pixel(m.x1_m, m.y0_m) - pixel(m.x1_m, m.y1_m)).norm();
        view.mark_heights_px.push_back((left + right) / 2);
      }
    }
    views.push_back(std::move(view));
  }
  return views;
}

std::vector<TablePlacement> sample_placements(const Workspace& workspace, const FlatSheet& sheet,
                                              int grid_steps, int yaw_steps, int random_count,
                                              std::uint32_t seed) {
  std::vector<TablePlacement> placements;
  // Centres that keep the whole sheet inside the workspace, at this yaw; false if none.
  auto allowed = [&](double yaw, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
    const Eigen::Vector2d e = sheet_half_extent_m(sheet, yaw);
    lo = {workspace.x_min_m + e.x(), workspace.y_min_m + e.y()};
    hi = {workspace.x_max_m - e.x(), workspace.y_max_m - e.y()};
    return lo.x() <= hi.x() && lo.y() <= hi.y();
  };
  for (int k = 0; k < yaw_steps; ++k) {
    const double yaw = 2 * std::numbers::pi * k / yaw_steps;
    Eigen::Vector2d lo, hi;
    if (!allowed(yaw, lo, hi)) continue;
    for (int i = 0; i < grid_steps; ++i) {
      for (int j = 0; j < grid_steps; ++j) {
        const double a = grid_steps > 1 ? static_cast<double>(i) / (grid_steps - 1) : 0.5;
        const double b = grid_steps > 1 ? static_cast<double>(j) / (grid_steps - 1) : 0.5;
        placements.push_back({lo.x() + a * (hi.x() - lo.x()), lo.y() + b * (hi.y() - lo.y()), yaw});
      }
    }
  }
  std::mt19937 rng(seed);
  for (int n = 0, tries = 0; n < random_count && tries < 100 * random_count; ++tries) {
    const double yaw = 2 * std::numbers::pi * unit_uniform(rng);
    const double a = unit_uniform(rng), b = unit_uniform(rng);
    Eigen::Vector2d lo, hi;
    if (!allowed(yaw, lo, hi)) continue;
    placements.push_back({lo.x() + a * (hi.x() - lo.x()), lo.y() + b * (hi.y() - lo.y()), yaw});
    ++n;
  }
  return placements;
}

Spread spread_of(std::vector<double> values) {
  Spread s;
  s.count = values.size();
  if (values.empty()) return s;
  s.min = *std::min_element(values.begin(), values.end());
  s.max = *std::max_element(values.begin(), values.end());
  s.median = stats::median(std::move(values));
  return s;
}

CoverageReport measure_coverage(const CameraRig& rig, const FlatSheet& sheet,
                                const std::vector<TablePlacement>& placements,
                                const CoverageOptions& options) {
  CoverageReport report;
  report.placements = placements.size();
  report.cameras.resize(rig.size());
  report.placements_by_good_views.assign(rig.size() + 1, 0);
  report.min_full_views = rig.size();
  report.min_good_views = rig.size();
  std::vector<double> all_full, all_good, second_best;
  std::vector<std::vector<double>> per_camera;
  per_camera.resize(report.cameras.size());

  for (const TablePlacement& placement : placements) {
    std::size_t full = 0, good = 0;
    std::vector<double> view_minima;
    for (const SheetView& view : view_sheet(rig, sheet, placement, options.margin_px)) {
      if (!view.full) continue;
      ++full;
      CameraCoverage& camera = report.cameras[view.camera_index];
      ++camera.full_views;
      const auto [lo, hi] =
          std::minmax_element(view.mark_heights_px.begin(), view.mark_heights_px.end());
      const bool in_band = view.mark_heights_px.empty() ||
                           (*lo >= options.band_min_px && *hi <= options.band_max_px);
      if (!view.mark_heights_px.empty()) view_minima.push_back(*lo);
      all_full.insert(all_full.end(), view.mark_heights_px.begin(), view.mark_heights_px.end());
      per_camera[view.camera_index].insert(per_camera[view.camera_index].end(),
                                           view.mark_heights_px.begin(),
                                           view.mark_heights_px.end());
      if (in_band) {
        ++good;
        ++camera.good_views;
        all_good.insert(all_good.end(), view.mark_heights_px.begin(), view.mark_heights_px.end());
      }
    }
    std::sort(view_minima.rbegin(), view_minima.rend());
    second_best.push_back(view_minima.size() >= 2 ? view_minima[1] : 0.0);
    report.min_full_views = std::min(report.min_full_views, full);
    if (&placement == &placements.front() || good < report.min_good_views) {
      report.min_good_views = good;
      report.worst = placement;
    }
    ++report.placements_by_good_views[good];
  }
  if (placements.empty()) report.min_full_views = report.min_good_views = 0;
  report.mark_heights_full_px = spread_of(std::move(all_full));
  report.mark_heights_good_px = spread_of(std::move(all_good));
  report.per_placement_second_best_min_px = spread_of(std::move(second_best));
  for (std::size_t c = 0; c < rig.size(); ++c) {
    report.cameras[c].mark_heights_px = spread_of(std::move(per_camera[c]));
  }
  return report;
}

}  // namespace papertrack::geometry
