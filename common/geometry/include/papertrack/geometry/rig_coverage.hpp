#pragma once
// How well a rig sees a flat sheet lying anywhere on its table: which cameras see the whole
// sheet, and how tall its marks appear in their images. Used to design and check a rig
// (docs/rig.md); knows nothing of markers beyond rectangles.

#include <cstdint>
#include <vector>

#include "papertrack/geometry/camera_rig.hpp"

namespace papertrack::geometry {

/// A flat rectangular sheet carrying rectangular marks, in sheet coordinates: metres, origin at
/// the top-left corner of the face that is up, x right, y down (paper coordinates, markers.md).
struct FlatSheet {
  struct Mark {
    double x0_m = 0, y0_m = 0, x1_m = 0, y1_m = 0;  // an axis-aligned rectangle; height along y
  };
  double width_m = 0.210;   // A4
  double height_m = 0.297;  // A4
  std::vector<Mark> marks;
};

/// A sheet lying face up on the table: its centre at (x, y, 0), turned by yaw about world +z
/// (yaw 0: sheet x along world x, sheet y along world -y).
struct TablePlacement {
  double x_m = 0;
  double y_m = 0;
  double yaw_rad = 0;
};

/// World point of sheet point (sx, sy) for a placement.
Eigen::Vector3d sheet_point_world(const FlatSheet& sheet, const TablePlacement& placement,
                                  double sx_m, double sy_m);

/// Half extents (x, y) of the sheet's axis-aligned bounding box on the table at this yaw.
Eigen::Vector2d sheet_half_extent_m(const FlatSheet& sheet, double yaw_rad);

/// What one camera sees of one placed sheet.
struct SheetView {
  std::size_t camera_index = 0;
  /// The whole outline of the sheet (sampled along its edges) is seen, margin_px inside the image.
  bool full = false;
  /// Projected height of every mark (mean length of its projected left and right edges), in
  /// sheet.marks order; filled only when `full`.
  std::vector<double> mark_heights_px;
};

/// One view per camera of the rig, in rig order.
std::vector<SheetView> view_sheet(const CameraRig& rig, const FlatSheet& sheet,
                                  const TablePlacement& placement, double margin_px = 2.0);

/// Placements with the whole sheet inside the workspace: for each of yaw_steps yaws over a full
/// turn, a grid_steps x grid_steps grid spanning the allowed centres (their extremes included:
/// the sheet touching the workspace's edges and corners), plus random_count placements with
/// uniform random yaw and centre from a fixed seed (same sequence on every platform).
std::vector<TablePlacement> sample_placements(const Workspace& workspace, const FlatSheet& sheet,
                                              int grid_steps, int yaw_steps, int random_count,
                                              std::uint32_t seed);

/// min / median / max of a set of values (all zero for an empty set).
struct Spread {
  double min = 0, median = 0, max = 0;
  std::size_t count = 0;
};
Spread spread_of(std::vector<double> values);

/// A view is "good" when it is full and every mark is between band_min_px and band_max_px tall.
struct CoverageOptions {
  double margin_px = 2.0;
  double band_min_px = 55.0;
  double band_max_px = 130.0;
};

struct CameraCoverage {
  std::size_t full_views = 0;  // placements this camera sees fully
  std::size_t good_views = 0;
  Spread mark_heights_px;  // over its full views
};

struct CoverageReport {
  std::size_t placements = 0;
  std::size_t min_full_views = 0;                     // fewest cameras that see a placement fully
  std::size_t min_good_views = 0;                     // fewest good views of a placement
  std::vector<std::size_t> placements_by_good_views;  // [n] = placements with n good views
  TablePlacement worst;                               // a placement with min_good_views
  Spread mark_heights_full_px;                        // every mark of every full view
  Spread mark_heights_good_px;                        // every mark of every good view
  Spread per_placement_second_best_min_px;  // per placement: the second-largest over its full
                                            // views of the view's smallest mark
  std::vector<CameraCoverage> cameras;      // rig order
};

CoverageReport measure_coverage(const CameraRig& rig, const FlatSheet& sheet,
                                const std::vector<TablePlacement>& placements,
                                const CoverageOptions& options = {});

}  // namespace papertrack::geometry
