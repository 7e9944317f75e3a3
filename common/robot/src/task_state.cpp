#include "papertrack/robot/task_state.hpp"

namespace papertrack::robot {

const char* to_string(TaskOutcome outcome) {
  switch (outcome) {
    case TaskOutcome::kRunning:
      return "running";
    case TaskOutcome::kSucceeded:
      return "succeeded";
    case TaskOutcome::kFailed:
      return "failed";
  }
  return "?";
}

std::string path_string(const TaskState& state) {
  std::string path;
  for (const std::string& name : state.active_path) {
    if (!path.empty()) path += '/';
    path += name;
  }
  return path;
}

}  // namespace papertrack::robot
