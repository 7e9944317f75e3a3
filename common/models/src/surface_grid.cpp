#include "papertrack/models/surface_grid.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace papertrack::models {

std::string_view to_string(ModelKind kind) {
  switch (kind) {
    case ModelKind::kSoftMax:
      return "softmax";
    case ModelKind::kPhysics:
      return "physics";
    case ModelKind::kIsometric:
      return "isometric";
  }
  return "unknown";
}

SurfaceGrid make_paper_grid(const markers::SheetSpec& paper, int cols, int rows) {
  if (cols < 2 || rows < 2) throw std::invalid_argument("a surface grid needs >= 2 x 2 nodes");
  SurfaceGrid grid;
  grid.cols = cols;
  grid.rows = rows;
  const auto n = static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows);
  grid.paper_mm.reserve(n);
  grid.nodes_m.reserve(n);
  grid.normals.assign(n, Eigen::Vector3d::UnitZ());
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector2d p(paper.width_mm * c / (cols - 1), paper.height_mm * r / (rows - 1));
      grid.paper_mm.push_back(p);
      grid.nodes_m.emplace_back(p.x() * 1e-3, p.y() * 1e-3, 0.0);
    }
  }
  return grid;
}

Eigen::Vector2i grid_size_for(const markers::SheetLayout& layout, int quads_per_marker) {
  if (quads_per_marker < 1) throw std::invalid_argument("quads_per_marker must be >= 1");
  return {layout.spec().cols * quads_per_marker + 1, layout.spec().rows * quads_per_marker + 1};
}

void update_normals(SurfaceGrid& grid) {
  const int cols = grid.cols, rows = grid.rows;
  grid.normals.resize(grid.nodes_m.size());
  const auto at = [&](int c, int r) -> const Eigen::Vector3d& {
    return grid.nodes_m[static_cast<std::size_t>(r * cols + c)];
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      // Paper x and y tangents; their cross product is paper +z.
      const Eigen::Vector3d du = at(std::min(c + 1, cols - 1), r) - at(std::max(c - 1, 0), r);
      const Eigen::Vector3d dv = at(c, std::min(r + 1, rows - 1)) - at(c, std::max(r - 1, 0));
      const Eigen::Vector3d n = du.cross(dv);
      const double norm = n.norm();
      grid.normals[static_cast<std::size_t>(r * cols + c)] =
          norm > 0 && std::isfinite(norm) ? Eigen::Vector3d(n / norm) : Eigen::Vector3d::UnitZ();
    }
  }
}

geometry::RegularGrid regular_grid(const SurfaceGrid& grid) {
  if (grid.paper_mm.empty())
    return {grid.cols, grid.rows, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  const Eigen::Vector2d first = grid.paper_mm.front(), last = grid.paper_mm.back();
  return {grid.cols, grid.rows, first, last - first};
}

Eigen::Vector3d surface_point_m(const SurfaceGrid& grid, const Eigen::Vector2d& paper_mm) {
  return geometry::interpolate_bilinear(regular_grid(grid), grid.nodes_m, paper_mm);
}

Pose3 sheet_frame(const SurfaceGrid& grid, const markers::SheetSpec& paper) {
  // Kabsch: the rotation taking flat paper points (metres, centred) onto the centred nodes.
  const Eigen::Vector3d centre_paper(paper.width_mm * 0.5e-3, paper.height_mm * 0.5e-3, 0.0);
  Eigen::Vector3d mean_world = Eigen::Vector3d::Zero();
  for (const auto& x : grid.nodes_m)
    mean_world += x;
  mean_world /= static_cast<double>(grid.nodes_m.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < grid.nodes_m.size(); ++i) {
    const Eigen::Vector3d p(grid.paper_mm[i].x() * 1e-3, grid.paper_mm[i].y() * 1e-3, 0.0);
    cov += (grid.nodes_m[i] - mean_world) * (p - centre_paper).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1.0;
  const Eigen::Matrix3d world_R_paper = svd.matrixU() * d * svd.matrixV().transpose();

  // Sheet axes in paper coordinates: x along the long edge, z = front normal = paper -z.
  const bool long_edge_is_y = paper.height_mm >= paper.width_mm;
  const Eigen::Vector3d x_p = long_edge_is_y ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d z_p = -Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d paper_R_sheet;
  paper_R_sheet << x_p, z_p.cross(x_p), z_p;

  Pose3 world_T_sheet = Pose3::Identity();
  world_T_sheet.linear() = world_R_paper * paper_R_sheet;
  world_T_sheet.translation() =
      surface_point_m(grid, Eigen::Vector2d(paper.width_mm * 0.5, paper.height_mm * 0.5));
  return world_T_sheet;
}

markers::Face face_up(const Pose3& world_T_sheet) {
  return world_T_sheet.linear()(2, 2) >= 0 ? markers::Face::kFront : markers::Face::kBack;
}

}  // namespace papertrack::models
