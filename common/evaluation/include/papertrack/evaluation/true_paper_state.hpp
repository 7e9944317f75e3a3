#pragma once
// A known sheet as a model would report it: the evaluation's oracle (the controller fed the
// simulator's true sheet instead of the tracked one) and the analytic sheets of the task tests.

#include <Eigen/Core>
#include <functional>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::evaluation {

/// The world point of a paper point (mm) of a known sheet.
using SurfacePoint = std::function<Eigen::Vector3d(const Eigen::Vector2d& paper_mm)>;

/// A PaperState on the models' grid for the layout: every node and every marker centre read off
/// `surface_m` at its paper point (marker orientations from the grid's tangents), the centre frame
/// and face up computed as the models do, all markers seen, data_time_s = time_s.
models::PaperState paper_state_on(const SurfacePoint& surface_m, const markers::SheetLayout& layout,
                                  double time_s);

/// paper_state_on the simulator's true sheet.
models::PaperState true_paper_state(const sim::SheetMesh& truth, const markers::SheetLayout& layout,
                                    double time_s);

}  // namespace papertrack::evaluation
