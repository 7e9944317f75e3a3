#pragma once
// The rule every robot driver keeps: a hand that has had no command for longer than the deadline
// stops where it is (and reports kCommandTimeout) until a new command arrives. A controller that
// dies, hangs or loses its link therefore never leaves a hand moving towards an old target.

namespace papertrack::robot {

class CommandDeadline {
 public:
  explicit CommandDeadline(double deadline_s = 0.3);

  /// A command arrived at now_s (the driver's clock).
  void command_arrived(double now_s);
  /// True while the newest command is younger than the deadline; false before the first one.
  bool live(double now_s) const;
  /// True once the deadline has passed since the newest command (not before any command).
  bool expired(double now_s) const;
  double deadline_s() const { return deadline_s_; }

 private:
  double deadline_s_;
  double last_command_s_;
  bool any_ = false;
};

}  // namespace papertrack::robot
