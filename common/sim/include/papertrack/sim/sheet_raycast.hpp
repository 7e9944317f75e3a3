#pragma once
// Rays against the sheet's surface, for visibility: is a paper point hidden from a camera by
// another part of the sheet? Each cell of the node grid is split into two triangles, (p00, p10,
// p11) and (p00, p11, p01); cells are grouped into blocks of about sqrt(cells) cells with
// bounding boxes, so a ray tests the few blocks it crosses and then their cells' boxes.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "papertrack/sim/world_state.hpp"

namespace papertrack::sim {

class SheetRaycaster {
 public:
  /// Copies the mesh's nodes. Throws std::invalid_argument for a malformed mesh.
  explicit SheetRaycaster(const SheetMesh& mesh);

  struct Hit {
    double distance_m = 0.0;  // along the ray
    double x_mm = 0.0;        // paper point hit
    double y_mm = 0.0;
  };

  /// Nearest crossing of the ray origin + s direction, 0 < s < max_distance_m (direction need not
  /// be unit; s is then in its units).
  std::optional<Hit> first_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                               double max_distance_m) const;

  /// True when the open segment from..to crosses the sheet at a paper point more than
  /// exclude_radius_mm away from (x_mm, y_mm): the test for a paper point at `to` seen from `from`,
  /// which ignores the surface around the point itself.
  bool segment_blocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double x_mm,
                       double y_mm, double exclude_radius_mm) const;

  /// Paper size of one cell.
  double cell_width_mm() const { return cell_w_mm_; }
  double cell_height_mm() const { return cell_h_mm_; }

 private:
  struct Box {
    Eigen::Vector3d lo, hi;
  };
  template <typename Accept>
  bool visit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_s,
             Accept&& accept) const;

  int cols_ = 0, rows_ = 0;  // nodes
  int block_cells_ = 1;      // block edge, in cells
  int block_cols_ = 0, block_rows_ = 0;
  double cell_w_mm_ = 0.0, cell_h_mm_ = 0.0;
  std::vector<Eigen::Vector3d> nodes_;
  std::vector<Box> cell_boxes_;   // (rows-1) x (cols-1)
  std::vector<Box> block_boxes_;  // block_rows x block_cols
};

}  // namespace papertrack::sim
