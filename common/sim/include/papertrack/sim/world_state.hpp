#pragma once
// The synthetic world's state at one instant: the sheet's surface, the hands over it, and the
// table. Scenarios produce it, the renderer draws it for every camera, and ground truth is read
// from it. Units: metres in the world (table plane z = 0, z up), millimetres in paper coordinates
// (markers.md), seconds.

#include <Eigen/Core>
#include <vector>

#include "papertrack/markers/sheet_layout.hpp"

namespace papertrack::sim {

/// The sheet as a regular grid of nodes over its paper rectangle: node (i, j), i = 0..cols-1
/// along paper x, j = 0..rows-1 along paper y, sits at paper point (i W / (cols - 1),
/// j H / (rows - 1)) mm and at world point nodes_m[j * cols + i]. Between nodes the surface is
/// bilinear. The front face is the one seen from the side opposite to paper z = x cross y.
struct SheetMesh {
  double width_mm = 210.0;
  double height_mm = 297.0;
  int cols = 0;
  int rows = 0;
  std::vector<Eigen::Vector3d> nodes_m;

  const Eigen::Vector3d& node(int i, int j) const {
    return nodes_m[static_cast<std::size_t>(j) * cols + i];
  }
  /// World point of a paper point (bilinear between nodes; clamped to the paper). Throws
  /// std::invalid_argument when the mesh is malformed (cols or rows < 2, nodes_m.size() !=
  /// cols * rows, or a size <= 0).
  Eigen::Vector3d point_m(double x_mm, double y_mm) const;
  /// Unit normal of the surface at a paper point, pointing out of the FRONT face: minus the
  /// normalised cross product of the bilinear patch's derivatives along paper x and paper y.
  /// On a cell boundary the cell after it (larger i, j) is used. Zero for a collapsed cell.
  /// Throws like point_m.
  Eigen::Vector3d front_normal(double x_mm, double y_mm) const;
};

/// A capsule: all points within radius_m of the segment a_m..b_m.
struct Capsule {
  Eigen::Vector3d a_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_m = Eigen::Vector3d::Zero();
  double radius_m = 0.01;
};

/// A hand-like occluder: palm and finger capsules, drawn in one grey level.
struct HandShape {
  std::vector<Capsule> parts;
  double grey = 150.0;
};

struct WorldState {
  double time_s = 0.0;
  SheetMesh sheet;
  std::vector<HandShape> hands;
  double table_grey = 90.0;
};

}  // namespace papertrack::sim
