#pragma once
// A frame on the modelled surface at a paper point: what a model reports as the pose of a marker
// it does not see (its centre on the surface, its axes the surface's tangents), and the marker
// bookkeeping every model shares.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "papertrack/estimation/marker_pose.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"

namespace papertrack::models {

/// The marker frame (observation.hpp) the surface has at `paper_mm`: origin at the surface point,
/// x the tangent along paper x, z = x cross (tangent along paper y) (paper +z), y = z cross x.
/// Tangents by central differences of the bilinear surface over half a cell.
Pose3 surface_pose(const SurfaceGrid& grid, const Eigen::Vector2d& paper_mm);

/// True when a pose can be used: an id of the layout, a finite rotation that is a rotation, a
/// finite translation, and finite dots.
bool is_usable_pose(const estimation::MarkerPose& pose, const markers::SheetLayout& layout);

/// One MarkerState per marker of the layout, ascending id, all unseen at the identity.
std::vector<MarkerState> initial_marker_states(const markers::SheetLayout& layout);

/// Paper centre (mm) of every marker of the layout, in the order of initial_marker_states.
std::vector<Eigen::Vector2d> marker_centres_mm(const markers::SheetLayout& layout);

/// RMS distance (m) of these markers' observed centres from the surface's points at their paper
/// centres; 0 for none.
double centre_residual_rms_m(const SurfaceGrid& grid, std::span<const estimation::MarkerPose> seen,
                             const markers::SheetLayout& layout);

}  // namespace papertrack::models
