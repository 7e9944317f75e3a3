#include "papertrack/dds/convert_robot.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "papertrack/dds/convert_values.hpp"
#include "papertrack/dds/incarnation.hpp"

namespace papertrack::dds {
namespace {

using Reason = std::optional<std::string>;

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

/// A reason when `value` is not finite or below `min` (or above `max`).
Reason out_of_range(std::string_view what, double value, double min, double max = INFINITY) {
  if (!std::isfinite(value)) return std::string(what) + " is not finite";
  if (value < min) return std::string(what) + " " + number(value) + " is below " + number(min);
  if (value > max) return std::string(what) + " " + number(value) + " is above " + number(max);
  return std::nullopt;
}

Reason pose_problem(std::string_view what, const papertrack_msg_QuatPose& pose) {
  if (!is_finite(pose)) return std::string(what) + " is not finite";
  if (!is_unit_quaternion(pose)) return std::string(what) + " has a non-unit quaternion";
  return std::nullopt;
}

/// Hand ids known (0 left, 1 right) and each at most once.
template <class Hands>
Reason hands_problem(const Hands& hands) {
  if (hands._length > kMaxHands)
    return std::to_string(hands._length) + " hands (at most " + std::to_string(kMaxHands) + ")";
  bool seen[2] = {false, false};
  for (const auto& h : elements(hands)) {
    if (h.hand > 1) return "unknown hand id " + std::to_string(h.hand);
    if (seen[h.hand]) return "hand " + std::to_string(h.hand) + " twice";
    seen[h.hand] = true;
  }
  return std::nullopt;
}

std::string hand_prefix(std::uint8_t hand) {
  return "hand " + std::to_string(hand) + ": ";
}

std::uint8_t hand_id(robot::HandSide side) {
  return static_cast<std::uint8_t>(side);
}
robot::HandSide hand_side(std::uint8_t id) {
  return id == 0 ? robot::HandSide::kLeft : robot::HandSide::kRight;
}

template <class Message>
void throw_if_malformed(std::string_view topic, const Message& message) {
  if (const Reason reason = why_malformed(message))
    throw std::invalid_argument(std::string(topic) + ": " + *reason);
}

}  // namespace

// ---- RobotCommand

Owned<RobotCommandMsg> to_robot_command_msg(std::string_view robot_id,
                                            const robot::RobotCommand& command) {
  Owned<RobotCommandMsg> m;
  assign(m->robot_id, robot_id);
  m->sequence_number = command.sequence_number;
  m->time_ns = to_ns(command.time_s);
  auto hands = resize(m->hands, command.hands.size(), kMaxHands);
  for (std::size_t i = 0; i < hands.size(); ++i) {
    const robot::HandCommand& c = command.hands[i];
    hands[i].hand = hand_id(c.hand);
    hands[i].world_T_wrist_target = to_quat_msg(c.world_T_wrist_target);
    hands[i].finger_opening_m = c.finger_opening_m;
    hands[i].stiffness = c.stiffness;
    hands[i].max_speed_m_s = c.max_speed_m_s;
  }
  throw_if_malformed("RobotCommand", *m);
  return m;
}

std::optional<std::string> why_malformed(const RobotCommandMsg& m) {
  if (Reason r = hands_problem(m.hands)) return r;
  for (const auto& h : elements(m.hands)) {
    const std::string prefix = hand_prefix(h.hand);
    if (Reason r = pose_problem("world_T_wrist_target", h.world_T_wrist_target)) return prefix + *r;
    if (Reason r = out_of_range("finger_opening_m", h.finger_opening_m, 0.0)) return prefix + *r;
    if (Reason r = out_of_range("stiffness", h.stiffness, 0.0, 1.0)) return prefix + *r;
    if (Reason r = out_of_range("max_speed_m_s", h.max_speed_m_s, 0.0)) return prefix + *r;
  }
  return std::nullopt;
}

robot::RobotCommand to_robot_command(const RobotCommandMsg& m) {
  throw_if_malformed("RobotCommand", m);
  robot::RobotCommand command;
  command.sequence_number = m.sequence_number;
  command.time_s = to_seconds(m.time_ns);
  for (const auto& h : elements(m.hands))
    command.hands.push_back({hand_side(h.hand), from_msg(h.world_T_wrist_target),
                             h.finger_opening_m, h.stiffness, h.max_speed_m_s});
  return command;
}

// ---- HandState

void fill_hand_state(papertrack_msg_HandState& out, const robot::HandState& hand) {
  out.hand = hand_id(hand.hand);
  out.world_T_wrist = to_quat_msg(hand.world_T_wrist);
  out.finger_opening_m = hand.finger_opening_m;
  auto tips = resize(out.fingertips, hand.fingertips.size(), kMaxFingertips);
  for (std::size_t i = 0; i < tips.size(); ++i) {
    tips[i].position_m = to_msg(hand.fingertips[i].position_m);
    tips[i].in_contact = hand.fingertips[i].in_contact;
    tips[i].normal_force_n = hand.fingertips[i].normal_force_n;
  }
  out.reached = hand.reached;
  out.moving = hand.moving;
  out.holding = hand.holding;
  out.faults = hand.faults;
}

std::optional<std::string> why_malformed(const papertrack_msg_HandState& h) {
  const std::string prefix = hand_prefix(h.hand);
  if (h.hand > 1) return "unknown hand id " + std::to_string(h.hand);
  if (Reason r = pose_problem("world_T_wrist", h.world_T_wrist)) return prefix + *r;
  if (Reason r = out_of_range("finger_opening_m", h.finger_opening_m, 0.0)) return prefix + *r;
  if (h.fingertips._length > kMaxFingertips)
    return prefix + std::to_string(h.fingertips._length) + " fingertips (at most " +
           std::to_string(kMaxFingertips) + ")";
  for (const auto& tip : elements(h.fingertips)) {
    if (!std::isfinite(tip.position_m.x) || !std::isfinite(tip.position_m.y) ||
        !std::isfinite(tip.position_m.z))
      return prefix + "a fingertip position is not finite";
    if (Reason r = out_of_range("a fingertip's normal_force_n", tip.normal_force_n, 0.0))
      return prefix + *r;
  }
  return std::nullopt;
}

robot::HandState to_hand_state(const papertrack_msg_HandState& h) {
  throw_if_malformed("HandState", h);
  robot::HandState hand;
  hand.hand = hand_side(h.hand);
  hand.world_T_wrist = from_msg(h.world_T_wrist);
  hand.finger_opening_m = h.finger_opening_m;
  for (const auto& tip : elements(h.fingertips))
    hand.fingertips.push_back({from_msg(tip.position_m), tip.in_contact, tip.normal_force_n});
  hand.reached = h.reached;
  hand.moving = h.moving;
  hand.holding = h.holding;
  hand.faults = h.faults;
  return hand;
}

// ---- RobotState

Owned<RobotStateMsg> to_robot_state_msg(std::string_view robot_id, const robot::RobotState& state) {
  Owned<RobotStateMsg> m;
  stamp_incarnation(m->incarnation);
  assign(m->robot_id, robot_id);
  m->time_ns = to_ns(state.time_s);
  m->last_command_sequence = state.last_command_sequence;
  auto hands = resize(m->hands, state.hands.size(), kMaxHands);
  for (std::size_t i = 0; i < hands.size(); ++i)
    fill_hand_state(hands[i], state.hands[i]);
  throw_if_malformed("RobotState", *m);
  return m;
}

std::optional<std::string> why_malformed(const RobotStateMsg& m) {
  if (Reason r = hands_problem(m.hands)) return r;
  for (const auto& h : elements(m.hands))
    if (Reason r = why_malformed(h)) return r;
  return std::nullopt;
}

robot::RobotState to_robot_state(const RobotStateMsg& m) {
  throw_if_malformed("RobotState", m);
  robot::RobotState state;
  state.time_s = to_seconds(m.time_ns);
  state.last_command_sequence = m.last_command_sequence;
  for (const auto& h : elements(m.hands))
    state.hands.push_back(to_hand_state(h));
  return state;
}

// ---- TaskState

namespace {
papertrack_msg_TaskOutcome to_msg(robot::TaskOutcome outcome) {
  switch (outcome) {
    case robot::TaskOutcome::kSucceeded:
      return papertrack_msg_TASK_SUCCEEDED;
    case robot::TaskOutcome::kFailed:
      return papertrack_msg_TASK_FAILED;
    case robot::TaskOutcome::kRunning:
      break;
  }
  return papertrack_msg_TASK_RUNNING;
}
robot::TaskOutcome from_msg(papertrack_msg_TaskOutcome outcome) {
  switch (outcome) {
    case papertrack_msg_TASK_SUCCEEDED:
      return robot::TaskOutcome::kSucceeded;
    case papertrack_msg_TASK_FAILED:
      return robot::TaskOutcome::kFailed;
    default:
      return robot::TaskOutcome::kRunning;
  }
}
}  // namespace

Owned<TaskStateMsg> to_task_state_msg(std::string_view task_id, const robot::TaskState& state) {
  Owned<TaskStateMsg> m;
  stamp_incarnation(m->incarnation);
  assign(m->task_id, task_id);
  m->time_ns = to_ns(state.time_s);
  auto path = resize(m->active_path, state.active_path.size(), kMaxTaskDepth);
  for (std::size_t i = 0; i < path.size(); ++i)
    assign(path[i], state.active_path[i]);
  assign(m->leaf_state, state.leaf_state);
  m->time_in_state_s = state.time_in_state_s;
  assign(m->last_event, state.last_event);
  assign(m->reason, state.reason);
  m->transitions = state.transitions;
  m->retries = state.retries;
  m->outcome = to_msg(state.outcome);
  assign(m->failure_cause, state.failure_cause);
  throw_if_malformed("TaskState", *m);
  return m;
}

std::optional<std::string> why_malformed(const TaskStateMsg& m) {
  if (m.active_path._length > kMaxTaskDepth)
    return "active_path of " + std::to_string(m.active_path._length) + " states (at most " +
           std::to_string(kMaxTaskDepth) + ")";
  const auto path = elements(m.active_path);
  if (!path.empty() && text(path.back()) != text(m.leaf_state))
    return "leaf_state '" + std::string(text(m.leaf_state)) + "' is not the active path's last '" +
           std::string(text(path.back())) + "'";
  if (Reason r = out_of_range("time_in_state_s", m.time_in_state_s, 0.0)) return r;
  const std::int32_t outcome = wire_value(m.outcome);
  if (outcome != papertrack_msg_TASK_RUNNING && outcome != papertrack_msg_TASK_SUCCEEDED &&
      outcome != papertrack_msg_TASK_FAILED)
    return "unknown outcome " + std::to_string(outcome);
  if (m.outcome == papertrack_msg_TASK_FAILED && text(m.failure_cause).empty())
    return "outcome failed without a cause";
  return std::nullopt;
}

robot::TaskState to_task_state(const TaskStateMsg& m) {
  throw_if_malformed("TaskState", m);
  robot::TaskState state;
  state.time_s = to_seconds(m.time_ns);
  for (const auto& name : elements(m.active_path))
    state.active_path.emplace_back(text(name));
  state.leaf_state = text(m.leaf_state);
  state.time_in_state_s = m.time_in_state_s;
  state.last_event = text(m.last_event);
  state.reason = text(m.reason);
  state.transitions = m.transitions;
  state.retries = m.retries;
  state.outcome = from_msg(m.outcome);
  state.failure_cause = text(m.failure_cause);
  return state;
}

}  // namespace papertrack::dds
