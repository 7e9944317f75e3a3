#include "papertrack/geometry/grid_interpolation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace papertrack::geometry {

GridCell locate_cell(const RegularGrid& grid, const Eigen::Vector2d& point_mm) {
  if (grid.cols < 2 || grid.rows < 2 || !(grid.extent_mm.x() > 0) || !(grid.extent_mm.y() > 0))
    throw std::invalid_argument("RegularGrid: needs cols, rows >= 2 and a positive extent");
  // A NaN would pass std::clamp and make the cell index undefined.
  if (std::isnan(point_mm.x()) || std::isnan(point_mm.y()))
    throw std::invalid_argument("RegularGrid: the point to locate is NaN");
  const double gx = std::clamp((point_mm.x() - grid.origin_mm.x()) / grid.extent_mm.x(), 0.0, 1.0) *
                    (grid.cols - 1);
  const double gy = std::clamp((point_mm.y() - grid.origin_mm.y()) / grid.extent_mm.y(), 0.0, 1.0) *
                    (grid.rows - 1);
  GridCell c;
  c.col = std::min(static_cast<int>(gx), grid.cols - 2);
  c.row = std::min(static_cast<int>(gy), grid.rows - 2);
  c.u = gx - c.col;
  c.v = gy - c.row;
  return c;
}

BilinearStencil bilinear_stencil(const RegularGrid& grid, const Eigen::Vector2d& point_mm) {
  const GridCell c = locate_cell(grid, point_mm);
  const double u = c.u, v = c.v;
  BilinearStencil s;
  s.node = {grid.index(c.col, c.row), grid.index(c.col + 1, c.row), grid.index(c.col, c.row + 1),
            grid.index(c.col + 1, c.row + 1)};
  s.weight = {(1 - u) * (1 - v), u * (1 - v), (1 - u) * v, u * v};
  return s;
}

Eigen::Vector3d interpolate_bilinear(const RegularGrid& grid,
                                     std::span<const Eigen::Vector3d> nodes,
                                     const Eigen::Vector2d& point_mm) {
  const BilinearStencil s = bilinear_stencil(grid, point_mm);
  if (nodes.size() != static_cast<std::size_t>(grid.cols) * static_cast<std::size_t>(grid.rows))
    throw std::invalid_argument("RegularGrid: needs cols * rows nodes");
  return interpolate(s, nodes);
}

}  // namespace papertrack::geometry
