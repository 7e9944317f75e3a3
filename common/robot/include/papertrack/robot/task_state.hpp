#pragma once
// What the task controller says of itself (the DDS topic TaskState carries exactly this): where
// its hierarchical state machine is, how it got there, and how the task is going. A value type
// beside the robot interface because the task controller, the demo and drivers that log it all
// read it, and none of them should need the controller's library to do so.

#include <cstdint>
#include <string>
#include <vector>

namespace papertrack::robot {

enum class TaskOutcome : std::uint8_t {
  kRunning = 0,
  kSucceeded = 1,
  kFailed = 2,  // TaskState::failure_cause says why
};

struct TaskState {
  double time_s = 0.0;
  /// The active states from the root to the leaf, e.g. {"pick", "grasp", "approach"}.
  std::vector<std::string> active_path;
  std::string leaf_state;        // the active leaf (active_path.back())
  double time_in_state_s = 0.0;  // since the leaf was entered
  std::string last_event;        // the event that caused the last transition
  std::string reason;            // why that transition was taken, one line
  std::uint64_t transitions = 0;
  std::uint32_t retries = 0;  // attempts repeated after a recoverable failure
  TaskOutcome outcome = TaskOutcome::kRunning;
  std::string failure_cause;  // with kFailed: why; empty otherwise
};

/// "running", "succeeded" or "failed".
const char* to_string(TaskOutcome outcome);
/// The active path joined with '/', root first: "pickup/attempt/bulge/close" ("" when empty).
std::string path_string(const TaskState& state);

}  // namespace papertrack::robot
