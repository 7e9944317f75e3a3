#pragma once
// Bilinear interpolation over a regular grid of nodes spanning a rectangle: the paper models'
// node grids (models::SurfaceGrid, the isometric solve mesh) and the simulator's sheet
// (sim::SheetMesh). One place for the cell lookup and its border rules, so that every grid of the
// project is read the same way.

#include <Eigen/Core>
#include <array>
#include <span>

namespace papertrack::geometry {

/// cols x rows nodes over the rectangle [origin_mm, origin_mm + extent_mm]: node (c, r), c =
/// 0..cols-1 along x and r = 0..rows-1 along y, sits at origin_mm + (c extent_mm.x / (cols - 1),
/// r extent_mm.y / (rows - 1)) and is stored at index r * cols + c (row-major). Only the layout:
/// the node values live with the caller.
struct RegularGrid {
  int cols = 0;
  int rows = 0;
  Eigen::Vector2d origin_mm = Eigen::Vector2d::Zero();
  Eigen::Vector2d extent_mm = Eigen::Vector2d::Zero();

  int index(int c, int r) const { return r * cols + c; }
};

/// Where a point falls in a grid: the cell, named by its node of smallest indices (col, row), and
/// the point's coordinates (u, v) in [0, 1] within it (u along x from column col to col + 1, v
/// along y from row row to row + 1).
struct GridCell {
  int col = 0;
  int row = 0;
  double u = 0.0;
  double v = 0.0;
};

/// The cell of `point_mm` after clamping it to the grid's rectangle. A point on a boundary between
/// cells belongs to the cell after it (larger col or row), except on the last column and row,
/// which belong to the last cell (u or v = 1). Throws std::invalid_argument when cols or rows < 2,
/// an extent is not > 0, or a coordinate of the point is NaN.
GridCell locate_cell(const RegularGrid& grid, const Eigen::Vector2d& point_mm);

/// A point as a weighted sum of the four nodes of its cell: node indices (RegularGrid::index) and
/// bilinear weights (non-negative, summing to 1) in the order (col, row), (col + 1, row),
/// (col, row + 1), (col + 1, row + 1).
struct BilinearStencil {
  std::array<int, 4> node{};
  std::array<double, 4> weight{};
};

/// The stencil of `point_mm` (clamped to the grid, as locate_cell, and throwing like it).
BilinearStencil bilinear_stencil(const RegularGrid& grid, const Eigen::Vector2d& point_mm);

/// sum_k weight[k] * nodes[node[k]]. The nodes must be those of the stencil's grid (not checked:
/// this is the solvers' inner loop).
inline Eigen::Vector3d interpolate(const BilinearStencil& s,
                                   std::span<const Eigen::Vector3d> nodes) {
  return s.weight[0] * nodes[s.node[0]] + s.weight[1] * nodes[s.node[1]] +
         s.weight[2] * nodes[s.node[2]] + s.weight[3] * nodes[s.node[3]];
}

/// The bilinear surface through `nodes` (row-major, RegularGrid::index) at `point_mm`, clamped to
/// the grid's rectangle. Throws like locate_cell, and when nodes.size() != cols * rows.
Eigen::Vector3d interpolate_bilinear(const RegularGrid& grid,
                                     std::span<const Eigen::Vector3d> nodes,
                                     const Eigen::Vector2d& point_mm);

}  // namespace papertrack::geometry
