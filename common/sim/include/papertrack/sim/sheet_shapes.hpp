#pragma once
// Closed-form shapes of a sheet of paper: flat placements and developable bends about straight
// generator lines. A sheet bent about generators is isometric to the flat sheet when its
// cross-section is parametrised by arc length, so every shape here keeps paper distances exactly
// (the node grid's edges are chords of arcs and shorten only by s^2 / (24 R^2) for spacing s
// and radius R). Paper coordinates are millimetres (markers.md), the world is in metres.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::sim {

/// Height of the mid-surface of a sheet lying on the table: half of 0.1 mm paper.
inline constexpr double kSheetRestHeight_m = 0.05e-3;

/// Nodes along a paper side of length_mm so that the spacing is at most max_spacing_mm (>= 2).
int node_count_for_spacing(double length_mm, double max_spacing_mm);

/// Where the flat sheet would lie: paper point (x, y) mm maps to origin_m + 1e-3 (x x_axis +
/// y y_axis). The axes are orthonormal world directions.
struct SheetPlacement {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();  // world point of paper (0, 0)
  Eigen::Vector3d x_axis = Eigen::Vector3d::UnitX();   // world direction of paper +x
  Eigen::Vector3d y_axis = -Eigen::Vector3d::UnitY();  // world direction of paper +y

  Eigen::Vector3d point_m(double x_mm, double y_mm) const {
    return origin_m + 1e-3 * (x_mm * x_axis + y_mm * y_axis);
  }
  /// World direction of a paper direction (dx, dy).
  Eigen::Vector3d direction(double dx, double dy) const { return dx * x_axis + dy * y_axis; }
  /// Normal out of the front face of the flat sheet: -(x_axis cross y_axis).
  Eigen::Vector3d front_normal() const { return -x_axis.cross(y_axis); }
};

/// A sheet of width_mm x height_mm lying flat on the table (mid-surface at z_m) with its centre at
/// (x_m, y_m), turned by yaw_rad about world +z. Front up: yaw 0 puts paper x along world +x and
/// paper y along world -y (as geometry::TablePlacement); back up: paper y along world +y, so the
/// sheet is turned over about its x axis.
SheetPlacement table_placement(double width_mm, double height_mm, double x_m, double y_m,
                               double yaw_rad, markers::Face face_up,
                               double z_m = kSheetRestHeight_m);

/// Curvature kappa (1/mm) on the arc-length interval [s0_mm, s1_mm] of a profile. Positive
/// kappa turns the profile towards the front normal (the sheet bends with its front face on the
/// concave side).
struct CurvaturePiece {
  double s0_mm = 0.0;
  double s1_mm = 0.0;
  double curvature_per_mm = 0.0;
};

/// The cross-section of a developable sheet: a unit-speed plane curve c(s) = (across, up) mm with
/// c(0) = (0, 0) and heading 0 at s = 0, curvature given by non-overlapping pieces and zero
/// elsewhere (straight). Evaluated in closed form (circular arcs and lines).
class BendProfile {
 public:
  BendProfile() = default;
  /// Throws std::invalid_argument if a piece is empty, reversed, not finite or overlaps another.
  explicit BendProfile(std::vector<CurvaturePiece> pieces);

  Eigen::Vector2d point_mm(double s_mm) const;
  double heading_rad(double s_mm) const;
  const std::vector<CurvaturePiece>& pieces() const { return pieces_; }

 private:
  struct Knot {
    double s_mm = 0.0;
    double heading_rad = 0.0;
    Eigen::Vector2d point_mm = Eigen::Vector2d::Zero();
  };
  // Knots at every piece end and at 0, sorted by s, with the curve's state there; between two
  // knots the curvature is constant.
  std::vector<CurvaturePiece> pieces_;
  std::vector<Knot> knots_;
  std::vector<double> curvature_after_;  // curvature between knots_[k] and knots_[k + 1]
};

/// A sheet bent about generator lines: the paper point p has arc length s = (p - origin) . a
/// across the generators, a = (cos across_angle, sin across_angle) in paper coordinates, and
/// g = (-sin, cos) along them. Its world point is placement(origin) + 1e-3 (along g_w +
/// c_across(s) a_w + c_up(s) n), with g_w, a_w the world images of g, a and n the placement's
/// front normal.
struct GeneratorBend {
  Eigen::Vector2d origin_mm = Eigen::Vector2d::Zero();
  double across_angle_rad = 0.0;
  BendProfile profile;

  /// World point of a paper point.
  Eigen::Vector3d point_m(const SheetPlacement& placement, double x_mm, double y_mm) const;
};

/// A cols x rows node grid over a width_mm x height_mm sheet: flat, or bent.
SheetMesh flat_mesh(double width_mm, double height_mm, int cols, int rows,
                    const SheetPlacement& placement);
SheetMesh bent_mesh(double width_mm, double height_mm, int cols, int rows,
                    const SheetPlacement& placement, const GeneratorBend& bend);

/// Lowest node height of a mesh.
double lowest_z_m(const SheetMesh& mesh);
/// Moves the mesh vertically so that its lowest node is at z_m (a sheet resting on the table).
void rest_on_table(SheetMesh& mesh, double z_m = kSheetRestHeight_m);

/// Largest relative deviation |edge / nominal - 1| over the grid's edges (between horizontal and
/// between vertical neighbours), nominal = width/(cols-1) or height/(rows-1).
double max_edge_strain(const SheetMesh& mesh);

}  // namespace papertrack::sim
