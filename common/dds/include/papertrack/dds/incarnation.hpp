#pragma once
// The incarnation of this process (docs/topics.md, "Incarnation"): a random 64-bit id made once
// per process start, the host name and the start time. Every writer of a state topic (Paper3D,
// RobotState, TaskState) names it in each sample, so that a reader sees when its source changed
// (a restart, a standby that took over) and why a counter such as update_number jumped. The one
// place it is made: the per-topic conversions (to_paper3d, to_robot_state_msg,
// to_task_state_msg) stamp it, so no writer can forget.

#include <cstdint>
#include <string>

#include "papertrack_common.h"

namespace papertrack::dds {

struct Incarnation {
  std::uint64_t random_id = 0;  // never 0 for a real process (0: "not sent", an older writer)
  std::string host;
  std::int64_t started_ns = 0;  // dds_time() when it was made (at the first use)

  bool operator==(const Incarnation&) const = default;
};

/// This process's incarnation: made on first use (thread-safe), the same for the process's life.
const Incarnation& process_incarnation();

/// Writes this process's incarnation into a message's field.
void stamp_incarnation(papertrack_msg_Incarnation& field);

/// The incarnation a received message names (id 0: a writer built before incarnations).
Incarnation incarnation_of(const papertrack_msg_Incarnation& field);

}  // namespace papertrack::dds
