#include "papertrack/robot_sim/sheet_start.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace papertrack::robot_sim {
namespace {

// Uniform in [a, b) from the engine's bits: the same numbers with every standard library (the
// std distributions' algorithms are not specified).
double uniform(std::mt19937& rng, double a, double b) {
  return a + (b - a) * (static_cast<double>(rng()) / 4294967296.0);
}

}  // namespace

sim::GeneratorBend curl_bend(double height_mm, double rolled_mm, double radius_mm) {
  if (!(rolled_mm > 0.0 && rolled_mm < height_mm) || !(radius_mm > 0.0))
    throw std::invalid_argument("curl: rolled length " + std::to_string(rolled_mm) +
                                " mm must lie in (0, " + std::to_string(height_mm) +
                                ") and the radius be positive");
  // Generators along paper x, arc length along paper y from the start of the roll; positive
  // curvature turns towards the front normal, i.e. up for a sheet lying front up.
  return sim::GeneratorBend{Eigen::Vector2d(0.0, height_mm - rolled_mm), 0.5 * std::numbers::pi,
                            sim::BendProfile({{0.0, rolled_mm, 1.0 / radius_mm}})};
}

SheetStart sheet_start(double width_mm, double height_mm, double x_m, double y_m, double yaw_rad,
                       double curl_mm) {
  SheetStart start;
  start.placement =
      sim::table_placement(width_mm, height_mm, x_m, y_m, yaw_rad, markers::Face::kFront);
  if (curl_mm > 0.0) start.bend = curl_bend(height_mm, curl_mm);
  return start;
}

StartArea reachable_start_area(const RobotWorldOptions& world,
                               const std::optional<geometry::Workspace>& cameras_workspace) {
  StartArea area;
  if (cameras_workspace) {
    area.x_min_m = cameras_workspace->x_min_m;
    area.x_max_m = cameras_workspace->x_max_m;
    area.y_min_m = cameras_workspace->y_min_m;
    area.y_max_m = cameras_workspace->y_max_m;
  }
  area.x_min_m = std::max(area.x_min_m, world.workspace_min_m.x());
  area.x_max_m = std::min(area.x_max_m, world.workspace_max_m.x());
  area.y_min_m = std::max(area.y_min_m, world.workspace_min_m.y());
  area.y_max_m = std::min(area.y_max_m, world.workspace_max_m.y());
  return area;
}

SheetStart random_sheet_start(std::uint32_t seed, double width_mm, double height_mm,
                              const StartArea& area) {
  const double x0 = area.x_min_m + area.margin_m, x1 = area.x_max_m - area.margin_m;
  const double y0 = area.y_min_m + area.margin_m, y1 = area.y_max_m - area.margin_m;
  const double half_w = 0.5e-3 * width_mm, half_h = 0.5e-3 * height_mm;
  // Fits at some yaw at least: the shorter side along the area's shorter side.
  const double short_side = std::min(x1 - x0, y1 - y0), long_side = std::max(x1 - x0, y1 - y0);
  if (!(2 * std::min(half_w, half_h) <= short_side && 2 * std::max(half_w, half_h) <= long_side))
    throw std::invalid_argument("random_sheet_start: a " + std::to_string(width_mm) + " x " +
                                std::to_string(height_mm) + " mm sheet does not fit in the area");
  std::mt19937 rng(seed);
  for (int attempt = 0; attempt < 100000; ++attempt) {
    const double yaw = uniform(rng, -std::numbers::pi, std::numbers::pi);
    // The placed sheet's half extents along world x and y.
    const double ex = half_w * std::abs(std::cos(yaw)) + half_h * std::abs(std::sin(yaw));
    const double ey = half_w * std::abs(std::sin(yaw)) + half_h * std::abs(std::cos(yaw));
    const double x = uniform(rng, x0, x1), y = uniform(rng, y0, y1);
    if (x - ex < x0 || x + ex > x1 || y - ey < y0 || y + ey > y1) continue;
    const bool curled = uniform(rng, 0.0, 1.0) < area.curl_probability;
    const double curl_mm = curled ? uniform(rng, 30.0, 60.0) : 0.0;
    return sheet_start(width_mm, height_mm, x, y, yaw, curl_mm);
  }
  throw std::invalid_argument("random_sheet_start: no start fits the area");
}

StartPose start_pose(const SheetStart& start, double width_mm, double height_mm) {
  const sim::SheetPlacement& p = start.placement;
  const Eigen::Vector3d centre = p.point_m(0.5 * width_mm, 0.5 * height_mm);
  return {centre.x(), centre.y(), std::atan2(p.x_axis.y(), p.x_axis.x())};
}

}  // namespace papertrack::robot_sim
