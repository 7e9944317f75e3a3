#include "papertrack/sim/world_state.hpp"

#include <Eigen/Geometry>
#include <stdexcept>

#include "papertrack/geometry/grid_interpolation.hpp"

namespace papertrack::sim {
namespace {

// The mesh's node layout for geometry's interpolation, after checking the mesh is well formed.
geometry::RegularGrid checked_grid(const SheetMesh& mesh) {
  if (mesh.cols < 2 || mesh.rows < 2 ||
      mesh.nodes_m.size() != static_cast<std::size_t>(mesh.cols) * mesh.rows ||
      !(mesh.width_mm > 0) || !(mesh.height_mm > 0)) {
    throw std::invalid_argument(
        "SheetMesh: needs cols, rows >= 2, cols*rows nodes and a positive size");
  }
  return {mesh.cols, mesh.rows, Eigen::Vector2d::Zero(),
          Eigen::Vector2d(mesh.width_mm, mesh.height_mm)};
}

}  // namespace

Eigen::Vector3d SheetMesh::point_m(double x_mm, double y_mm) const {
  return geometry::interpolate(geometry::bilinear_stencil(checked_grid(*this), {x_mm, y_mm}),
                               nodes_m);
}

Eigen::Vector3d SheetMesh::front_normal(double x_mm, double y_mm) const {
  // On a cell boundary the cell after it (geometry::locate_cell's rule), as documented.
  const geometry::GridCell c = geometry::locate_cell(checked_grid(*this), {x_mm, y_mm});
  const Eigen::Vector3d& p00 = node(c.col, c.row);
  const Eigen::Vector3d& p10 = node(c.col + 1, c.row);
  const Eigen::Vector3d& p01 = node(c.col, c.row + 1);
  const Eigen::Vector3d& p11 = node(c.col + 1, c.row + 1);
  // Partial derivatives of the bilinear patch along paper x (u) and paper y (v); their cross
  // product is paper z, which points out of the back face, so the front normal is its opposite.
  const Eigen::Vector3d d_u = (1 - c.v) * (p10 - p00) + c.v * (p11 - p01);
  const Eigen::Vector3d d_v = (1 - c.u) * (p01 - p00) + c.u * (p11 - p10);
  const Eigen::Vector3d back = d_u.cross(d_v);
  const double norm = back.norm();
  if (!(norm > 0)) return Eigen::Vector3d::Zero();  // a collapsed cell has no normal
  return -back / norm;
}

}  // namespace papertrack::sim
