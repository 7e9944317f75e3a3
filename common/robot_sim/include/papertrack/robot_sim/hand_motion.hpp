#pragma once
// Bounded kinematic motion of one hand towards its newest target: the wrist's position with a
// speed and an acceleration bound (it brakes so as to stop at the target), its orientation with a
// turn-rate bound, and the finger opening with a speed bound. Pure arithmetic, no physics: the
// simulated robot (robot_world.hpp) moves its kinematic fingertips along what this produces.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace papertrack::robot_sim {

struct MotionLimits {
  double max_speed_m_s = 0.10;         // wrist, when the command gives none
  double max_accel_m_s2 = 0.5;         // wrist
  double max_turn_rad_s = 1.0;         // wrist orientation
  double max_finger_speed_m_s = 0.05;  // rate of change of the opening
};

class HandMotion {
 public:
  HandMotion(const Eigen::Isometry3d& world_T_wrist, double opening_m);

  /// A new target (replaces the old one). speed_m_s <= 0: the limits' default; a speed above the
  /// limit is capped to it.
  void set_target(const Eigen::Isometry3d& world_T_wrist, double opening_m, double speed_m_s);
  /// Stops where it is: velocity zero, the target becomes the current pose.
  void stop();
  /// Advances by dt_s under the limits.
  void advance(double dt_s, const MotionLimits& limits);
  /// Moves the current pose (not the target) by a translation: used to clamp the hand.
  void shift(const Eigen::Vector3d& delta_m);

  Eigen::Isometry3d world_T_wrist() const;
  double opening_m() const { return opening_m_; }
  const Eigen::Vector3d& velocity_m_s() const { return velocity_m_s_; }
  /// At the target to within 0.5 mm, 5 mrad and 0.5 mm of opening.
  bool reached() const;
  /// Anything still changing (wrist velocity, or not at the target).
  bool moving() const;
  const Eigen::Isometry3d& target() const { return target_; }
  double target_opening_m() const { return target_opening_m_; }

 private:
  Eigen::Vector3d position_m_;
  Eigen::Quaterniond rotation_;
  Eigen::Vector3d velocity_m_s_ = Eigen::Vector3d::Zero();
  double opening_m_;
  Eigen::Isometry3d target_;
  double target_opening_m_;
  double speed_m_s_ = 0.0;
};

}  // namespace papertrack::robot_sim
