#pragma once
// The robot's clock as a controller sees it: the time of its newest RobotState (RobotState::time_s)
// carried forward by the controller's own clock between samples. A simulated robot whose world
// steps slower than real time (a loaded machine) stamps its states with world time, which falls
// behind the controller's clock; timeouts and waits for motions then belong on the robot's clock,
// or every motion seems slow. A real robot's clock runs at real time, and this is that clock
// shifted by the link's latency.
//
// now(t) = t - offset, offset = arrival - time_s of the newest state; monotonic (a later state
// that shows the robot behind holds the clock until it catches up). A time on the controller's
// clock (a camera's capture stamp) maps to the robot's with the same offset.

namespace papertrack::robot {

class RobotClock {
 public:
  /// A RobotState stamped `robot_time_s` arrived at `local_s` (the controller's clock).
  void on_state(double robot_time_s, double local_s);
  /// The robot's time at `local_s`; before any state, `local_s` itself. Never decreases, except
  /// once at the first state (the clocks' bases may differ by any amount).
  double now(double local_s);
  /// A time on the controller's clock (e.g. a capture stamp) on the robot's clock.
  double to_robot(double local_s) const { return local_s - offset_s_; }
  /// The controller's clock minus the robot's (0 before any state).
  double offset_s() const { return offset_s_; }

 private:
  double offset_s_ = 0.0;
  double last_now_s_ = 0.0;
  bool any_state_ = false;
  bool any_now_ = false;
};

}  // namespace papertrack::robot
