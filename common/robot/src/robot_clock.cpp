#include "papertrack/robot/robot_clock.hpp"

#include <algorithm>

namespace papertrack::robot {

void RobotClock::on_state(double robot_time_s, double local_s) {
  offset_s_ = local_s - robot_time_s;
  if (!any_state_) any_now_ = false;  // the first state may move the clock back: allowed once
  any_state_ = true;
}

double RobotClock::now(double local_s) {
  const double t = local_s - offset_s_;
  last_now_s_ = any_now_ ? std::max(last_now_s_, t) : t;
  any_now_ = true;
  return last_now_s_;
}

}  // namespace papertrack::robot
