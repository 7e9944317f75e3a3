#pragma once
// The simulated robot and the sheet it handles (docs/robot_sim.md): a Bullet soft-body sheet of
// its own on a table (z = 0), and two hands whose rubber fingertips are kinematic spheres moved
// towards the newest robot::RobotCommand with bounded speed and acceleration. It speaks the robot
// contract (common/robot) and produces the renderer's sim::SheetMesh and sim::HandShape, so the
// existing cameras can film it. No DDS here: services wire it to the topics.
//
// Contact model, in short (the docs have the whole of it):
// - Normal contact of fingertips with the sheet is Bullet's (node against sphere, kKHR = 1).
// - Pressing: each finger is compliant along the table normal. A fingertip commanded below the
//   sheet on the table stops there; the depth of its command below that contact, times the press
//   stiffness, its side's share (thumb side and finger side press equally) and the hand's
//   stiffness (0..1), is its pressing force (capped, in proportion).
// - Friction: the sheet nodes under a pressing fingertip stick to it (their table-plane position
//   follows the fingertip) while the sheet's tangential pull on them (the force that moved their
//   mass off the sticking point within a substep, m dx / dt^2) stays below mu x their share of
//   the pressing force; otherwise they slip (the sticking point is dragged along). A fingertip
//   that touches without pressing exerts no friction beyond Bullet's own, which does not drag the
//   sheet. The pressed sheet lies on the fingertip's curved lower surface.
// - Buckling seed: compressed, flat-lying free nodes get a small upward velocity, because
//   position-based links give a flat compressed sheet no direction out of its plane.
// - Pinch: when two fingertips of one hand from opposite sides both touch the sheet, with the
//   sheet between them, closer than 2 radii + sheet thickness + a tolerance, the simulation
//   anchors the nodes they touch to them (Bullet anchors); the anchors go when the fingers open.
//   HandState::holding reports that.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <vector>

#include "papertrack/robot/hand_geometry.hpp"
#include "papertrack/robot/robot_types.hpp"
#include "papertrack/robot_sim/hand_motion.hpp"
#include "papertrack/sim/sheet_shapes.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::robot_sim {

/// The sheet's own physics: deliberately not the tracker's PhysicsModel (finer mesh, own
/// stiffness and damping), so the tracker never gets its own model back as truth.
struct SheetPhysics {
  double width_mm = 210.0;
  double height_mm = 297.0;
  double node_spacing_mm = 7.5;    // 29 x 41 nodes for A4
  double mass_kg = 0.005;          // A4, 80 g/m^2
  double stretch_stiffness = 1.0;  // kLST of edges and diagonals
  double bending_stiffness = 0.5;  // kLST of the bending links (softer than paper: docs)
  int bending_distance = 4;        // bending links span 2..this many cells (rows, columns)
  double damping = 0.01;           // kDP
  int position_iterations = 6;     // piterations
  double margin_m = 0.0005;        // collision margin: the sheet's contact thickness is 2 x this
  double table_friction = 0.05;    // Bullet friction of the table (docs: velocity-based)
};

struct ContactModel {
  double contact_tolerance_m = 0.002;  // a node this far beyond a fingertip's surface touches it
  double press_stiffness_n_m = 500.0;  // pressing force per metre of command below the contact
  double max_press_force_n = 5.0;      // at stiffness 1; in proportion below
  double max_press_depth_m = 0.008;    // commands deeper than this clamp the hand (kCollision)
  double pinch_tolerance_m = 0.003;    // beyond 2 r + sheet thickness, for a pinch to close
  double release_opening_m = 0.003;    // opening beyond the one at closing releases a pinch
  /// The buckling seed (docs): a free node on the table whose links are compressed by more than
  /// buckle_strain gets up to buckle_seed_m_s upwards (full at 4 x buckle_strain).
  double buckle_strain = 0.0003;
  double buckle_seed_m_s = 0.2;
};

struct RobotWorldOptions {
  SheetPhysics sheet;
  ContactModel contact;
  MotionLimits motion;
  robot::HandGeometry right_hand = robot::HandGeometry::three_finger();
  robot::HandGeometry left_hand = robot::HandGeometry::two_finger();
  Eigen::Isometry3d right_start = Eigen::Isometry3d(Eigen::Translation3d(0.25, 0.0, 0.30));
  Eigen::Isometry3d left_start = Eigen::Isometry3d(Eigen::Translation3d(-0.25, 0.0, 0.30));
  double start_opening_m = 0.08;
  double substep_s = 1.0 / 600.0;
  double gravity_m_s2 = 9.81;
  double command_deadline_s = 0.3;
  /// The table: a square of this half size about the world origin (its edge lets a sheet
  /// overhang, to measure its droop).
  double table_half_size_m = 2.0;
  /// Wrist targets are clamped into this box (kTargetUnreachable).
  Eigen::Vector3d workspace_min_m = Eigen::Vector3d(-0.8, -0.8, 0.0);
  Eigen::Vector3d workspace_max_m = Eigen::Vector3d(0.8, 0.8, 0.8);
};

/// Where the sheet starts: flat on the table (table_placement), optionally bent (a slight curl).
/// Its rest shape is always the flat paper; the start shape is placed at rest on the table.
struct SheetStart {
  sim::SheetPlacement placement =
      sim::table_placement(210.0, 297.0, 0.0, 0.0, 0.0, markers::Face::kFront);
  std::optional<sim::GeneratorBend> bend;
};

class RobotWorld {
 public:
  /// Throws std::invalid_argument for options out of range.
  explicit RobotWorld(const RobotWorldOptions& options = {}, const SheetStart& start = {});
  ~RobotWorld();
  RobotWorld(const RobotWorld&) = delete;
  RobotWorld& operator=(const RobotWorld&) = delete;

  /// Takes a command in at now_s (the world's clock, time_s()): each named hand gets a new
  /// target; the others keep theirs. Throws std::invalid_argument for a non-finite target, a
  /// stiffness outside [0, 1], a negative speed or opening, or a hand named twice.
  void apply(const robot::RobotCommand& command, double now_s);
  /// Advances by dt_s in fixed substeps (the remainder carries over to the next call).
  void step(double dt_s);

  double time_s() const;
  robot::RobotState robot_state() const;
  /// The sheet on its own grid (cols x rows from node_spacing_mm).
  sim::SheetMesh sheet_mesh() const;
  /// The hands as capsules for the renderer: palm, fingers, fingertips.
  std::vector<sim::HandShape> hand_shapes() const;
  sim::WorldState world_state() const;

  /// Diagnostics: nodes sticking by friction to any fingertip, nodes anchored by a pinch.
  int sticking_nodes(std::optional<robot::HandSide> hand = std::nullopt) const;
  int anchored_nodes(robot::HandSide hand) const;
  const RobotWorldOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace papertrack::robot_sim
