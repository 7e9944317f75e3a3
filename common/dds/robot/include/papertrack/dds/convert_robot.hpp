#pragma once
// Library papertrack::dds_robot: the robot topics (RobotCommand, RobotState, TaskState) and the
// value types of common/robot (robot_types.hpp, task_state.hpp). The topics carry exactly those
// types plus their key (robot id, task id); docs/topics.md.
//
// A received sample is checked before it is converted: why_malformed() gives a one-line reason
// (NaN or infinity, a non-unit quaternion, an unknown hand id or one hand twice, more hands or
// fingertips than the bounds, a negative opening, speed or force, a stiffness outside 0..1, ...)
// and the to_*() readers throw std::invalid_argument with it. The writers check what they built
// the same way, so that a controller's bug is an exception where it happened, not a fault in the
// driver.

#include <optional>
#include <string>
#include <string_view>

#include "papertrack/dds/sample.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/robot/robot_types.hpp"
#include "papertrack/robot/task_state.hpp"

namespace papertrack::dds {

/// Bounds of idl/papertrack_robot.idl.
inline constexpr std::size_t kMaxFingertips = papertrack_msg_kMaxFingertips;
inline constexpr std::size_t kMaxTaskDepth = papertrack_msg_kMaxTaskDepth;

// ---- RobotCommand
/// Throws std::invalid_argument for a command why_malformed() refuses, std::length_error for a
/// robot id over 63 characters or more hands than kMaxHands.
Owned<RobotCommandMsg> to_robot_command_msg(std::string_view robot_id,
                                            const robot::RobotCommand& command);
std::optional<std::string> why_malformed(const RobotCommandMsg& message);
/// Throws std::invalid_argument("RobotCommand: <reason>") for a malformed sample.
robot::RobotCommand to_robot_command(const RobotCommandMsg& message);

// ---- RobotState (and the hands of WorldState's robot summary)
Owned<RobotStateMsg> to_robot_state_msg(std::string_view robot_id, const robot::RobotState& state);
std::optional<std::string> why_malformed(const RobotStateMsg& message);
robot::RobotState to_robot_state(const RobotStateMsg& message);

/// Fills `out` (which owns its fingertip sequence afterwards, freed with the sample it is in).
void fill_hand_state(papertrack_msg_HandState& out, const robot::HandState& hand);
std::optional<std::string> why_malformed(const papertrack_msg_HandState& hand);
robot::HandState to_hand_state(const papertrack_msg_HandState& hand);

// ---- TaskState
/// Throws std::length_error for a path deeper than kMaxTaskDepth or a name or reason too long.
Owned<TaskStateMsg> to_task_state_msg(std::string_view task_id, const robot::TaskState& state);
std::optional<std::string> why_malformed(const TaskStateMsg& message);
robot::TaskState to_task_state(const TaskStateMsg& message);

}  // namespace papertrack::dds
