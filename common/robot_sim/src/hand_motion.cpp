#include "papertrack/robot_sim/hand_motion.hpp"

#include <algorithm>
#include <cmath>

namespace papertrack::robot_sim {

HandMotion::HandMotion(const Eigen::Isometry3d& world_T_wrist, double opening_m)
    : position_m_(world_T_wrist.translation()),
      rotation_(world_T_wrist.rotation()),
      opening_m_(opening_m),
      target_(world_T_wrist),
      target_opening_m_(opening_m) {}

void HandMotion::set_target(const Eigen::Isometry3d& world_T_wrist, double opening_m,
                            double speed_m_s) {
  target_ = world_T_wrist;
  target_opening_m_ = opening_m;
  speed_m_s_ = speed_m_s;
}

void HandMotion::stop() {
  velocity_m_s_.setZero();
  target_ = world_T_wrist();
  target_opening_m_ = opening_m_;
}

void HandMotion::shift(const Eigen::Vector3d& delta_m) {
  position_m_ += delta_m;
}

void HandMotion::advance(double dt_s, const MotionLimits& limits) {
  const double vmax =
      speed_m_s_ > 0.0 ? std::min(speed_m_s_, limits.max_speed_m_s) : limits.max_speed_m_s;
  const double amax = limits.max_accel_m_s2;
  // Translation: the speed that still allows stopping at the target (v^2 = 2 a d), reached
  // within the acceleration bound.
  const Eigen::Vector3d to_target = target_.translation() - position_m_;
  const double distance = to_target.norm();
  Eigen::Vector3d desired = Eigen::Vector3d::Zero();
  if (distance > 1e-9) {
    const double speed = std::min({vmax, std::sqrt(2.0 * amax * distance), distance / dt_s});
    desired = to_target / distance * speed;
  }
  Eigen::Vector3d dv = desired - velocity_m_s_;
  const double dv_max = amax * dt_s;
  if (dv.norm() > dv_max) dv *= dv_max / dv.norm();
  velocity_m_s_ += dv;
  position_m_ += velocity_m_s_ * dt_s;
  if (distance < 1e-6 && velocity_m_s_.norm() < amax * dt_s) {
    position_m_ = target_.translation();
    velocity_m_s_.setZero();
  }

  // Orientation: along the shortest arc at a bounded rate.
  const Eigen::Quaterniond goal(target_.rotation());
  const double angle = rotation_.angularDistance(goal);
  if (angle > 1e-9) {
    const double t = std::min(1.0, limits.max_turn_rad_s * dt_s / angle);
    rotation_ = rotation_.slerp(t, goal).normalized();
  }

  // Opening.
  const double d_open = target_opening_m_ - opening_m_;
  const double step = limits.max_finger_speed_m_s * dt_s;
  opening_m_ += std::clamp(d_open, -step, step);
}

Eigen::Isometry3d HandMotion::world_T_wrist() const {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = rotation_.toRotationMatrix();
  pose.translation() = position_m_;
  return pose;
}

bool HandMotion::reached() const {
  return (target_.translation() - position_m_).norm() < 0.5e-3 &&
         rotation_.angularDistance(Eigen::Quaterniond(target_.rotation())) < 5e-3 &&
         std::abs(target_opening_m_ - opening_m_) < 0.5e-3;
}

bool HandMotion::moving() const {
  return velocity_m_s_.norm() > 1e-4 || !reached();
}

}  // namespace papertrack::robot_sim
