#pragma once
// What every model shares about its node grid: where the nodes sit on the paper, their normals,
// and the sheet's centre frame and face up made from them. One place, so that the three models
// report the same quantities the same way.

#include <Eigen/Core>

#include "papertrack/geometry/grid_interpolation.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"

namespace papertrack::models {

/// A cols x rows grid spanning the whole paper (node (0,0) at paper (0,0), node (cols-1, rows-1)
/// at the paper's far corner), every node at its flat place: world = (paper_mm / 1000, 0) with
/// paper z along world z. Throws std::invalid_argument when cols or rows < 2.
SurfaceGrid make_paper_grid(const markers::SheetSpec& paper, int cols, int rows);

/// cols x rows for `quads_per_marker` quads per marker pitch over the layout's marker grid
/// (4 x 4 quads per marker by default, fine enough for a bend within a marker): (markers across *
/// quads + 1) x (markers down * quads + 1).
Eigen::Vector2i grid_size_for(const markers::SheetLayout& layout, int quads_per_marker = 4);

/// Recomputes every node's unit normal (paper +z) from its neighbours by central differences.
void update_normals(SurfaceGrid& grid);

/// The grid's node layout (paper_mm.front() to paper_mm.back()) for geometry's interpolation;
/// an empty extent (which geometry refuses) when the grid has no nodes.
geometry::RegularGrid regular_grid(const SurfaceGrid& grid);

/// The surface point at a paper position, bilinear in the grid's cells (clamped to the paper;
/// geometry::interpolate_bilinear). Throws std::invalid_argument for a malformed grid.
Eigen::Vector3d surface_point_m(const SurfaceGrid& grid, const Eigen::Vector2d& paper_mm);

/// The sheet's centre frame (PaperState::world_T_sheet): origin at the surface point of the
/// paper's centre; orientation the rotation that best maps the flat paper onto the nodes
/// (Kabsch over all nodes), with x along the paper's long edge and z along the front's normal
/// (paper -z).
Pose3 sheet_frame(const SurfaceGrid& grid, const markers::SheetSpec& paper);

/// The face whose normal points up (world +z) in a sheet frame.
markers::Face face_up(const Pose3& world_T_sheet);

}  // namespace papertrack::models
