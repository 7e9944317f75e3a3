#pragma once
// PaperStates of sheets with a known shape, made analytically (no tracker): a sheet lying on the
// table at a place and yaw, flat or bent by a height field over the paper, as a model would
// report it (node grid, normals, marker poses, centre frame, face up). For the task controller's
// tests and benchmark, whose truth is the height field, never the code under test.

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <numbers>

#include "papertrack/evaluation/true_paper_state.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"

namespace papertrack::testing {

/// Where a sheet lies: its centre on the table and the yaw of its long axis (paper y) from world x.
struct SheetPlacement {
  Eigen::Vector2d centre_m = {0.4, 0.0};
  double yaw_rad = 0.0;
  bool face_down = false;
};

/// Height over the table (m) at a paper point (mm).
using HeightField = std::function<double(const Eigen::Vector2d& paper_mm)>;

inline HeightField flat_sheet() {
  return [](const Eigen::Vector2d&) { return 0.0; };
}

/// A ridge across the long axis: a raised cosine in paper y, centred at centre_y_mm, width_mm wide
/// at its base, height_m high; flat outside.
inline HeightField raised_cosine_ridge(double centre_y_mm, double width_mm, double height_m) {
  return [=](const Eigen::Vector2d& p) {
    const double d = (p.y() - centre_y_mm) / width_mm;
    if (std::abs(d) >= 0.5) return 0.0;
    return 0.5 * height_m * (1.0 + std::cos(2.0 * std::numbers::pi * d));
  };
}

/// The world point of a paper point (mm) of a sheet at `placement` bent by `height`: the paper's
/// centre at the placement's centre, paper y along the yaw, the front face up (paper z down)
/// unless face_down.
inline Eigen::Vector3d sheet_point_m(const SheetPlacement& placement,
                                     const markers::SheetSpec& spec, const HeightField& height,
                                     const Eigen::Vector2d& paper_mm) {
  const double u = (paper_mm.y() - 0.5 * spec.height_mm) * 1e-3;  // along the long axis
  double v = (paper_mm.x() - 0.5 * spec.width_mm) * 1e-3;         // across it
  if (placement.face_down) v = -v;                                // turned over about the long axis
  const double c = std::cos(placement.yaw_rad), s = std::sin(placement.yaw_rad);
  return {placement.centre_m.x() + c * u - s * v, placement.centre_m.y() + s * u + c * v,
          height(paper_mm)};
}

/// The PaperState a model would report for this sheet: the model grid of the standard layout,
/// every marker seen at its analytic centre (orientation from the grid's tangents), the centre
/// frame and face up computed as the models do.
inline models::PaperState make_paper_state(const SheetPlacement& placement,
                                           const HeightField& height, double data_time_s,
                                           const markers::SheetSpec& spec = {}) {
  return evaluation::paper_state_on(
      [&](const Eigen::Vector2d& paper_mm) {
        return sheet_point_m(placement, spec, height, paper_mm);
      },
      markers::SheetLayout::make(spec), data_time_s);
}

}  // namespace papertrack::testing
