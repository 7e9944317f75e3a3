// The robot topics' conversion piece (papertrack::dds_robot): round trips of RobotCommand,
// RobotState and TaskState through their IDL structs, and the rejection of malformed samples
// with a one-line reason. No DDS traffic.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "papertrack/dds/convert_robot.hpp"
#include "papertrack/dds/convert_values.hpp"

namespace papertrack::dds {
namespace {

Eigen::Isometry3d pose(double angle_rad, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  p.translation() = t;
  return p;
}

robot::RobotCommand two_hand_command() {
  robot::RobotCommand c;
  c.sequence_number = 42;
  c.time_s = 12.5;
  c.hands.push_back(
      {robot::HandSide::kLeft, pose(0.3, {0, 0, 1}, {0.1, -0.2, 0.3}), 0.05, 0.4, 0.25});
  // A rotation of more than pi/2 about an odd axis: the quaternion's sign is chosen on the wire.
  c.hands.push_back(
      {robot::HandSide::kRight, pose(2.9, {1, -2, 0.5}, {-0.4, 0.0, 0.12}), 0.0, 1.0, 0.0});
  return c;
}

robot::HandState hand_state(robot::HandSide side) {
  robot::HandState h;
  h.hand = side;
  h.world_T_wrist = pose(-1.2, {0.2, 1, 0}, {0.3, 0.2, 0.25});
  h.finger_opening_m = 0.031;
  h.fingertips = {{{0.31, 0.2, 0.15}, true, 2.5},
                  {{0.28, 0.21, 0.15}, false, 0.0},
                  {{0.28, 0.19, 0.15}, true, 0.75}};
  h.reached = true;
  h.moving = false;
  h.holding = true;
  h.faults = robot::kCommandTimeout | robot::kCollision;
  return h;
}

robot::TaskState failed_task() {
  robot::TaskState t;
  t.time_s = 3.25;
  t.active_path = {"pick", "lift", "pinch"};
  t.leaf_state = "pinch";
  t.time_in_state_s = 0.75;
  t.last_event = "EvSlipped";
  t.reason = "the left fingertips lost contact";
  t.transitions = 9;
  t.retries = 2;
  t.outcome = robot::TaskOutcome::kFailed;
  t.failure_cause = "three retries of the pinch slipped";
  return t;
}

TEST(DdsRobot, RobotCommandRoundTrip) {
  const robot::RobotCommand command = two_hand_command();
  const auto msg = to_robot_command_msg("arm", command);
  EXPECT_EQ(text(msg->robot_id), "arm");
  EXPECT_EQ(msg->time_ns, 12'500'000'000);
  const robot::RobotCommand back = to_robot_command(*msg);
  EXPECT_EQ(back.sequence_number, 42u);
  EXPECT_DOUBLE_EQ(back.time_s, 12.5);
  ASSERT_EQ(back.hands.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto &a = command.hands[i], &b = back.hands[i];
    EXPECT_EQ(b.hand, a.hand);
    EXPECT_TRUE(b.world_T_wrist_target.isApprox(a.world_T_wrist_target, 1e-12)) << i;
    EXPECT_EQ(b.finger_opening_m, a.finger_opening_m);
    EXPECT_EQ(b.stiffness, a.stiffness);
    EXPECT_EQ(b.max_speed_m_s, a.max_speed_m_s);
  }
  // The wire's quaternion is unit and has w >= 0.
  for (const auto& h : elements(msg->hands)) {
    EXPECT_TRUE(is_unit_quaternion(h.world_T_wrist_target, 1e-12));
    EXPECT_GE(h.world_T_wrist_target.quaternion_wxyz[0], 0.0);
  }
}

TEST(DdsRobot, RobotStateRoundTrip) {
  robot::RobotState state;
  state.time_s = 7.0;
  state.last_command_sequence = 41;
  state.hands = {hand_state(robot::HandSide::kRight), hand_state(robot::HandSide::kLeft)};
  state.hands[1].fingertips.resize(2);
  state.hands[1].faults = robot::kNoFault;
  const auto msg = to_robot_state_msg("arm", state);
  const robot::RobotState back = to_robot_state(*msg);
  EXPECT_DOUBLE_EQ(back.time_s, 7.0);
  EXPECT_EQ(back.last_command_sequence, 41u);
  ASSERT_EQ(back.hands.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto &a = state.hands[i], &b = back.hands[i];
    EXPECT_EQ(b.hand, a.hand);
    EXPECT_TRUE(b.world_T_wrist.isApprox(a.world_T_wrist, 1e-12));
    EXPECT_EQ(b.finger_opening_m, a.finger_opening_m);
    ASSERT_EQ(b.fingertips.size(), a.fingertips.size());
    for (std::size_t k = 0; k < a.fingertips.size(); ++k) {
      EXPECT_EQ(b.fingertips[k].position_m, a.fingertips[k].position_m);
      EXPECT_EQ(b.fingertips[k].in_contact, a.fingertips[k].in_contact);
      EXPECT_EQ(b.fingertips[k].normal_force_n, a.fingertips[k].normal_force_n);
    }
    EXPECT_EQ(b.reached, a.reached);
    EXPECT_EQ(b.moving, a.moving);
    EXPECT_EQ(b.holding, a.holding);
    EXPECT_EQ(b.faults, a.faults);
  }
}

TEST(DdsRobot, TaskStateRoundTrip) {
  const robot::TaskState task = failed_task();
  const auto msg = to_task_state_msg("pick-1", task);
  EXPECT_EQ(text(msg->task_id), "pick-1");
  const robot::TaskState back = to_task_state(*msg);
  EXPECT_DOUBLE_EQ(back.time_s, task.time_s);
  EXPECT_EQ(back.active_path, task.active_path);
  EXPECT_EQ(back.leaf_state, "pinch");
  EXPECT_EQ(back.time_in_state_s, 0.75);
  EXPECT_EQ(back.last_event, "EvSlipped");
  EXPECT_EQ(back.reason, task.reason);
  EXPECT_EQ(back.transitions, 9u);
  EXPECT_EQ(back.retries, 2u);
  EXPECT_EQ(back.outcome, robot::TaskOutcome::kFailed);
  EXPECT_EQ(back.failure_cause, task.failure_cause);

  robot::TaskState running;
  running.active_path = {"idle"};
  running.leaf_state = "idle";
  EXPECT_EQ(to_task_state(*to_task_state_msg("t", running)).outcome, robot::TaskOutcome::kRunning);
}

// `reason` is one line that names what is wrong; the reader refuses with it.
template <class Msg, class Read>
void expect_rejected(const Msg& msg, Read read, const std::string& names) {
  const auto reason = why_malformed(msg);
  ASSERT_TRUE(reason.has_value()) << "accepted; expected a reason naming " << names;
  EXPECT_NE(reason->find(names), std::string::npos) << *reason;
  EXPECT_EQ(reason->find('\n'), std::string::npos) << *reason;
  try {
    read(msg);
    ADD_FAILURE() << "read a malformed sample: " << *reason;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(*reason), std::string::npos) << e.what();
  }
}

TEST(DdsRobot, MalformedCommandsAreRejectedWithAReason) {
  const auto read = [](const RobotCommandMsg& m) { return to_robot_command(m); };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  {
    auto m = to_robot_command_msg("arm", two_hand_command());
    elements(m->hands)[0].world_T_wrist_target.translation_m[1] = nan;
    expect_rejected(*m, read, "not finite");
  }
  {
    auto m = to_robot_command_msg("arm", two_hand_command());
    elements(m->hands)[1].world_T_wrist_target.quaternion_wxyz[2] += 0.01;
    expect_rejected(*m, read, "non-unit quaternion");
  }
  {
    auto m = to_robot_command_msg("arm", two_hand_command());
    elements(m->hands)[1].hand = 7;
    expect_rejected(*m, read, "unknown hand id 7");
  }
  {
    auto m = to_robot_command_msg("arm", two_hand_command());
    elements(m->hands)[1].hand = 0;
    expect_rejected(*m, read, "hand 0 twice");
  }
  {
    auto m = to_robot_command_msg("arm", two_hand_command());
    elements(m->hands)[0].finger_opening_m = -0.001;
    expect_rejected(*m, read, "finger_opening_m");
  }
  {
    auto m = to_robot_command_msg("arm", two_hand_command());
    elements(m->hands)[0].stiffness = 1.5;
    expect_rejected(*m, read, "stiffness");
  }
  {
    // More hands than the bound (a foreign writer's sample; ours refuse to build it).
    Owned<RobotCommandMsg> m;
    auto hands = resize(m->hands, 3, 3);
    for (std::size_t i = 0; i < hands.size(); ++i) {
      hands[i].hand = static_cast<std::uint8_t>(i % 2);
      hands[i].world_T_wrist_target = to_quat_msg(Eigen::Isometry3d::Identity());
    }
    expect_rejected(*m, read, "3 hands");
  }
  // The writer refuses what the reader would.
  auto bad = two_hand_command();
  bad.hands[0].world_T_wrist_target.translation().x() = nan;
  EXPECT_THROW(to_robot_command_msg("arm", bad), std::invalid_argument);
  bad = two_hand_command();
  bad.hands.push_back(bad.hands[0]);
  EXPECT_THROW(to_robot_command_msg("arm", bad), std::length_error);
}

TEST(DdsRobot, MalformedStatesAreRejectedWithAReason) {
  const auto read = [](const RobotStateMsg& m) { return to_robot_state(m); };
  robot::RobotState state;
  state.hands = {hand_state(robot::HandSide::kLeft)};
  {
    auto m = to_robot_state_msg("arm", state);
    elements(m->hands)[0].world_T_wrist.quaternion_wxyz[0] = 0.0;
    elements(m->hands)[0].world_T_wrist.quaternion_wxyz[1] = 0.0;
    elements(m->hands)[0].world_T_wrist.quaternion_wxyz[2] = 0.0;
    elements(m->hands)[0].world_T_wrist.quaternion_wxyz[3] = 0.0;
    expect_rejected(*m, read, "non-unit quaternion");
  }
  {
    auto m = to_robot_state_msg("arm", state);
    elements(m->hands)[0].finger_opening_m = -0.02;
    expect_rejected(*m, read, "finger_opening_m");
  }
  {
    auto m = to_robot_state_msg("arm", state);
    elements(elements(m->hands)[0].fingertips)[2].position_m.z = INFINITY;
    expect_rejected(*m, read, "fingertip position");
  }
  {
    auto m = to_robot_state_msg("arm", state);
    elements(elements(m->hands)[0].fingertips)[0].normal_force_n = -1.0;
    expect_rejected(*m, read, "normal_force_n");
  }
  {
    auto m = to_robot_state_msg("arm", state);
    elements(m->hands)[0].hand = 2;
    expect_rejected(*m, read, "unknown hand id 2");
  }
  state.hands[0].fingertips.resize(kMaxFingertips + 1);
  EXPECT_THROW(to_robot_state_msg("arm", state), std::length_error);
}

TEST(DdsRobot, MalformedTaskStatesAreRejectedWithAReason) {
  const auto read = [](const TaskStateMsg& m) { return to_task_state(m); };
  {
    auto m = to_task_state_msg("t", failed_task());
    assign(m->leaf_state, "grasp");
    expect_rejected(*m, read, "leaf_state 'grasp'");
  }
  {
    auto m = to_task_state_msg("t", failed_task());
    assign(m->failure_cause, "");
    expect_rejected(*m, read, "without a cause");
  }
  {
    auto m = to_task_state_msg("t", failed_task());
    m->time_in_state_s = -0.5;
    expect_rejected(*m, read, "time_in_state_s");
  }
  {
    auto m = to_task_state_msg("t", failed_task());
    // A value no enumerator has, as a foreign writer could send.
    const std::int32_t nine = 9;
    static_assert(sizeof m->outcome == sizeof nine);
    std::memcpy(&m->outcome, &nine, sizeof nine);
    expect_rejected(*m, read, "unknown outcome 9");
  }
  auto deep = failed_task();
  deep.active_path.assign(kMaxTaskDepth + 1, "s");
  deep.leaf_state = "s";
  EXPECT_THROW(to_task_state_msg("t", deep), std::length_error);
}

}  // namespace
}  // namespace papertrack::dds
