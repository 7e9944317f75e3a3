#include "papertrack/robot/command_deadline.hpp"

#include <stdexcept>

namespace papertrack::robot {

CommandDeadline::CommandDeadline(double deadline_s)
    : deadline_s_(deadline_s), last_command_s_(0.0) {
  if (!(deadline_s > 0.0)) throw std::invalid_argument("command deadline must be > 0 s");
}

void CommandDeadline::command_arrived(double now_s) {
  last_command_s_ = now_s;
  any_ = true;
}

bool CommandDeadline::live(double now_s) const {
  return any_ && now_s - last_command_s_ <= deadline_s_;
}

bool CommandDeadline::expired(double now_s) const {
  return any_ && now_s - last_command_s_ > deadline_s_;
}

}  // namespace papertrack::robot
