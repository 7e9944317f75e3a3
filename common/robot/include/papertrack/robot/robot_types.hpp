#pragma once
// What a task controller asks of the robot's two hands, and what the robot says back. Free of any
// simulator detail, so that the simulated robot (papertrack::robot_sim) and a real arm driver
// implement the same contract; the DDS topics RobotCommand and RobotState carry exactly these.
//
// Frames: the world frame is the table's (z up, metres). A hand's wrist frame: origin at the
// wrist, +z from the fingertips towards the wrist (so a hand reaching down has +z up), +x the
// direction in which the fingers close and open (HandGeometry).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace papertrack::robot {

/// Which hand: the paper's right hand bulges the sheet, its left hand pinches and lifts it.
enum class HandSide : std::uint8_t { kLeft = 0, kRight = 1 };

/// The target of one hand. A command replaces the previous one: the driver moves towards the
/// newest target within its own speed and acceleration bounds.
struct HandCommand {
  HandSide hand = HandSide::kRight;
  Eigen::Isometry3d world_T_wrist_target = Eigen::Isometry3d::Identity();
  double finger_opening_m = 0.08;  // distance between the two sides' fingertip centres along x
  /// 1: the wrist holds its target against contact forces; towards 0 it yields to them (a
  /// compliant hand, used to hand the sheet over without dislodging it).
  double stiffness = 1.0;
  double max_speed_m_s = 0.0;  // wrist; 0: the driver's default
};

/// One command of the task controller: the hands named in it get new targets, the others keep
/// theirs. sequence_number grows by one per command of one controller.
struct RobotCommand {
  std::uint64_t sequence_number = 0;
  double time_s = 0.0;  // when it was issued
  std::vector<HandCommand> hands;
};

/// Fault bits of a hand (HandState::faults).
enum HandFault : std::uint32_t {
  kNoFault = 0,
  kCommandTimeout = 1u << 0,     // no command within the deadline: the hand stopped where it was
  kTargetUnreachable = 1u << 1,  // the target lies outside the workspace (clamped)
  kCollision = 1u << 2,          // the hand was stopped by the table or the other hand
};

struct FingertipState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // world, centre of the fingertip
  bool in_contact = false;                               // touches the sheet or the table
  double normal_force_n = 0.0;
};

struct HandState {
  HandSide hand = HandSide::kRight;
  Eigen::Isometry3d world_T_wrist = Eigen::Isometry3d::Identity();
  double finger_opening_m = 0.0;
  std::vector<FingertipState> fingertips;  // in HandGeometry's order
  bool reached = false;  // at the commanded target (within the driver's tolerance)
  bool moving = false;
  bool holding = false;  // the sheet is closed between fingertips of this hand
  std::uint32_t faults = kNoFault;
};

/// The robot as its driver sees it, published as a memory node (the newest state only).
struct RobotState {
  double time_s = 0.0;
  std::uint64_t last_command_sequence = 0;  // newest command taken in
  std::vector<HandState> hands;
};

}  // namespace papertrack::robot
