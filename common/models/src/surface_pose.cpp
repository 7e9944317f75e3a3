#include "papertrack/models/surface_pose.hpp"

#include <algorithm>
#include <cmath>

#include "papertrack/models/surface_grid.hpp"

namespace papertrack::models {

Pose3 surface_pose(const SurfaceGrid& grid, const Eigen::Vector2d& paper_mm) {
  const Eigen::Vector2d first = grid.paper_mm.front(), last = grid.paper_mm.back();
  const double hx = 0.5 * (last.x() - first.x()) / (grid.cols - 1);
  const double hy = 0.5 * (last.y() - first.y()) / (grid.rows - 1);
  // Clamp the stencil inside the paper so that edge markers still get two distinct points.
  const double x0 = std::max(first.x(), paper_mm.x() - hx),
               x1 = std::min(last.x(), paper_mm.x() + hx);
  const double y0 = std::max(first.y(), paper_mm.y() - hy),
               y1 = std::min(last.y(), paper_mm.y() + hy);
  const Eigen::Vector3d du =
      surface_point_m(grid, {x1, paper_mm.y()}) - surface_point_m(grid, {x0, paper_mm.y()});
  const Eigen::Vector3d dv =
      surface_point_m(grid, {paper_mm.x(), y1}) - surface_point_m(grid, {paper_mm.x(), y0});
  Pose3 pose = Pose3::Identity();
  pose.translation() = surface_point_m(grid, paper_mm);
  const Eigen::Vector3d ez = du.cross(dv);
  if (!(du.norm() > 0) || !(ez.norm() > 0) || !ez.allFinite()) return pose;
  const Eigen::Vector3d ex = du.normalized(), z = ez.normalized();
  pose.linear().col(0) = ex;
  pose.linear().col(1) = z.cross(ex);
  pose.linear().col(2) = z;
  return pose;
}

bool is_usable_pose(const estimation::MarkerPose& pose, const markers::SheetLayout& layout) {
  if (layout.find(pose.marker_id) == nullptr) return false;
  const Eigen::Matrix3d r = pose.world_T_marker.linear();
  if (!r.allFinite() || !pose.world_T_marker.translation().allFinite()) return false;
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6) return false;
  if (r.determinant() <= 0) return false;
  return std::all_of(pose.dots.begin(), pose.dots.end(), [](const estimation::EstimatedDot& d) {
    return d.world_m.allFinite() && d.paper_mm.allFinite();
  });
}

namespace {
std::vector<const markers::PlacedMarker*> by_id(const markers::SheetLayout& layout) {
  std::vector<const markers::PlacedMarker*> out;
  for (const auto& m : layout.markers())
    out.push_back(&m);
  std::sort(out.begin(), out.end(), [](auto* a, auto* b) { return a->id < b->id; });
  return out;
}
}  // namespace

std::vector<MarkerState> initial_marker_states(const markers::SheetLayout& layout) {
  std::vector<MarkerState> out;
  for (const auto* m : by_id(layout))
    out.push_back(MarkerState{.id = m->id, .seen = false, .world_T_marker = Pose3::Identity()});
  return out;
}

std::vector<Eigen::Vector2d> marker_centres_mm(const markers::SheetLayout& layout) {
  std::vector<Eigen::Vector2d> out;
  for (const auto* m : by_id(layout))
    out.emplace_back(m->center_mm.x, m->center_mm.y);
  return out;
}

double centre_residual_rms_m(const SurfaceGrid& grid, std::span<const estimation::MarkerPose> seen,
                             const markers::SheetLayout& layout) {
  double sum = 0;
  int n = 0;
  for (const auto& pose : seen) {
    const markers::PlacedMarker* m = layout.find(pose.marker_id);
    if (m == nullptr || !pose.center_m().allFinite()) continue;
    sum +=
        (surface_point_m(grid, {m->center_mm.x, m->center_mm.y}) - pose.center_m()).squaredNorm();
    ++n;
  }
  return n > 0 ? std::sqrt(sum / n) : 0.0;
}

}  // namespace papertrack::models
