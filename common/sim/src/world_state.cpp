#include "papertrack/sim/world_state.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace papertrack::sim {
namespace {

// The cell holding a paper point and the point's bilinear coordinates (u, v) in [0, 1] within it.
// A point on a cell boundary belongs to the cell after it, except on the paper's last row/column.
struct CellPoint {
  int i = 0;
  int j = 0;
  double u = 0.0;
  double v = 0.0;
};

CellPoint locate(const SheetMesh& mesh, double x_mm, double y_mm) {
  if (mesh.cols < 2 || mesh.rows < 2 ||
      mesh.nodes_m.size() != static_cast<std::size_t>(mesh.cols) * mesh.rows ||
      !(mesh.width_mm > 0) || !(mesh.height_mm > 0)) {
    throw std::invalid_argument(
        "SheetMesh: needs cols, rows >= 2, cols*rows nodes and a positive size");
  }
  const double cells_x = mesh.cols - 1;
  const double cells_y = mesh.rows - 1;
  const double gx = std::clamp(x_mm / mesh.width_mm, 0.0, 1.0) * cells_x;
  const double gy = std::clamp(y_mm / mesh.height_mm, 0.0, 1.0) * cells_y;
  CellPoint c;
  c.i = std::min(static_cast<int>(gx), mesh.cols - 2);
  c.j = std::min(static_cast<int>(gy), mesh.rows - 2);
  c.u = gx - c.i;
  c.v = gy - c.j;
  return c;
}

}  // namespace

Eigen::Vector3d SheetMesh::point_m(double x_mm, double y_mm) const {
  const CellPoint c = locate(*this, x_mm, y_mm);
  const Eigen::Vector3d& p00 = node(c.i, c.j);
  const Eigen::Vector3d& p10 = node(c.i + 1, c.j);
  const Eigen::Vector3d& p01 = node(c.i, c.j + 1);
  const Eigen::Vector3d& p11 = node(c.i + 1, c.j + 1);
  return (1 - c.v) * ((1 - c.u) * p00 + c.u * p10) + c.v * ((1 - c.u) * p01 + c.u * p11);
}

Eigen::Vector3d SheetMesh::front_normal(double x_mm, double y_mm) const {
  const CellPoint c = locate(*this, x_mm, y_mm);
  const Eigen::Vector3d& p00 = node(c.i, c.j);
  const Eigen::Vector3d& p10 = node(c.i + 1, c.j);
  const Eigen::Vector3d& p01 = node(c.i, c.j + 1);
  const Eigen::Vector3d& p11 = node(c.i + 1, c.j + 1);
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
