// papertrack-sim run --robot as the robot driver of the RobotCommand/RobotState contract, over
// loopback DDS: this test is the task controller (it publishes RobotCommand and reads
// RobotState). The command deadline (a hand stops within 0.3 s + one step of its last command and
// says kCommandTimeout), a hand reaching its target, and malformed commands dropped with a
// rate-limited warning while the driver keeps working, and papertrack-capture (synthetic)
// filming the robot world with its markers detected. Times are the RobotState's (the world's
// clock), so that a loaded machine slowing the world down does not fail the deadline check. Every
// process is a ChildProcess, stopped by its destructor also when an assertion fails. Domain ids
// 210-213 (213: with papertrack-capture).

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>

#include "papertrack/dds/convert_detections.hpp"
#include "papertrack/dds/convert_robot.hpp"
#include "papertrack/dds/domain.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/process/child_process.hpp"
#include "support/scratch.hpp"

namespace papertrack {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

constexpr double kRate_hz = 30.0;
constexpr double kDeadline_s = 0.3;
// The driver steps by the wall time since its last step, at most two periods.
constexpr double kMaxStep_s = 2.0 / kRate_hz;
constexpr double kSubstep_s = 1.0 / 600.0;  // RobotWorldOptions::substep_s

std::string loopback() {
  return std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/dds/loopback.xml";
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    ++n;
  return n;
}

const robot::HandState& hand(const robot::RobotState& s, robot::HandSide side) {
  for (const robot::HandState& h : s.hands)
    if (h.hand == side) return h;
  throw std::runtime_error("no such hand in RobotState");
}

// The simulated robot in a process of its own, and this test's controller end of the topics.
class RobotDriver : public ::testing::Test {
 protected:
  void start(int domain, const std::string& name) {
    dir_ = testing::scratch_dir("robot_driver_" + name);
    process::SpawnOptions options;
    options.argv = {SIM_PROGRAM,
                    "run",
                    "--robot",
                    "--rate",
                    "30",
                    "--domain",
                    std::to_string(domain),
                    "--config",
                    loopback(),
                    "--status-period",
                    "1"};
    options.stdout_path = dir_ / "sim.log";
    options.stderr_path = dir_ / "sim.err";
    sim_.emplace(process::ChildProcess::spawn(options));
    participant_.emplace(
        dds::Participant::create(dds::DomainConfig::resolve(domain, loopback()), "test"));
    command_topic_.emplace(*participant_);
    state_topic_.emplace(*participant_);
    commands_.emplace(*participant_, *command_topic_);
    states_.emplace(*participant_, *state_topic_);
    ASSERT_TRUE(commands_->wait_for_readers(1, 30000ms)) << read_text(dir_ / "sim.err");
    ASSERT_TRUE(states_->wait_for_writers(1, 30000ms));
    const auto first = next_state(30s);
    ASSERT_TRUE(first.has_value()) << "no RobotState";
    first_ = *first;
  }
  void TearDown() override {
    if (capture_) capture_->stop(5000ms);
    if (sim_) sim_->stop(5000ms);
  }

  /// Every RobotState that arrived since the last call, oldest first.
  std::vector<robot::RobotState> take_states() {
    std::vector<robot::RobotState> out;
    states_->take_all([&](const dds::RobotStateMsg& m, const dds::SampleInfo&) {
      out.push_back(dds::to_robot_state(m));
    });
    return out;
  }
  std::optional<robot::RobotState> next_state(Clock::duration timeout) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      auto got = take_states();
      if (!got.empty()) return got.back();
      std::this_thread::sleep_for(5ms);
    }
    return std::nullopt;
  }

  robot::RobotCommand command_to(const Eigen::Isometry3d& target, double opening_m) {
    robot::RobotCommand c;
    c.sequence_number = ++sequence_;
    c.time_s = dds::to_seconds(dds::now_ns());
    robot::HandCommand h;
    h.hand = robot::HandSide::kRight;
    h.world_T_wrist_target = target;
    h.finger_opening_m = opening_m;
    h.max_speed_m_s = 0.1;
    c.hands.push_back(h);
    return c;
  }
  void publish(const robot::RobotCommand& c) {
    commands_->write(*dds::to_robot_command_msg("sim", c));
  }

  fs::path dir_;
  std::optional<process::ChildProcess> sim_;
  std::optional<process::ChildProcess> capture_;
  std::optional<dds::Participant> participant_;
  std::optional<dds::Topic<dds::RobotCommandMsg>> command_topic_;
  std::optional<dds::Topic<dds::RobotStateMsg>> state_topic_;
  std::optional<dds::Writer<dds::RobotCommandMsg>> commands_;
  std::optional<dds::Reader<dds::RobotStateMsg>> states_;
  robot::RobotState first_;
  std::uint64_t sequence_ = 0;
};

TEST_F(RobotDriver, AHandStopsWithinTheDeadlineWhenCommandsStop) {
  start(210, "deadline");
  const Eigen::Isometry3d start_pose = hand(first_, robot::HandSide::kRight).world_T_wrist;
  Eigen::Isometry3d target = start_pose;
  target.translation().x() -= 0.40;  // 4 s away at 0.1 m/s: still moving when commands stop
  std::vector<robot::RobotState> states;
  const auto publish_until = Clock::now() + 1200ms;
  while (Clock::now() < publish_until) {
    publish(command_to(target, 0.08));
    for (auto& s : take_states())
      states.push_back(std::move(s));
    std::this_thread::sleep_for(100ms);
  }
  const std::uint64_t last = sequence_;
  const auto stopped_at = Clock::now();
  // Until the world has run 1.5 s past the last command (or 30 s of wall time).
  std::optional<double> last_taken_s;
  std::optional<Clock::duration> timeout_seen_after;
  const auto end = Clock::now() + 30s;
  while (Clock::now() < end) {
    for (auto& s : take_states()) {
      if (!last_taken_s && s.last_command_sequence == last) last_taken_s = s.time_s;
      if (!timeout_seen_after && (hand(s, robot::HandSide::kRight).faults & robot::kCommandTimeout))
        timeout_seen_after = Clock::now() - stopped_at;
      states.push_back(std::move(s));
    }
    if (last_taken_s && !states.empty() && states.back().time_s > *last_taken_s + 1.5) break;
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(last_taken_s.has_value()) << "the last command never showed in RobotState";
  ASSERT_TRUE(timeout_seen_after.has_value()) << "no kCommandTimeout";

  // The hand moved under the commands and was still moving when the last one was taken.
  const robot::RobotState* at_last = nullptr;
  const robot::RobotState* at_timeout = nullptr;
  for (const robot::RobotState& s : states) {
    if (!at_last && s.last_command_sequence == last) at_last = &s;
    if (at_last && !at_timeout &&
        (hand(s, robot::HandSide::kRight).faults & robot::kCommandTimeout))
      at_timeout = &s;
  }
  ASSERT_NE(at_last, nullptr);
  ASSERT_NE(at_timeout, nullptr);
  const robot::HandState& moving = hand(*at_last, robot::HandSide::kRight);
  EXPECT_TRUE(moving.moving);
  EXPECT_FALSE(moving.faults & robot::kCommandTimeout);
  EXPECT_GT((moving.world_T_wrist.translation() - start_pose.translation()).norm(), 0.02);

  // Stopped within the deadline plus one step of taking the last command (which happened within
  // one step before the state that first shows it), and not before the deadline.
  const double stop_after_s = at_timeout->time_s - at_last->time_s;
  std::printf(
      "last command taken at world t = %.3f s, kCommandTimeout %.3f s later (%.0f ms of "
      "wall time after the test stopped publishing)\n",
      at_last->time_s - first_.time_s, stop_after_s,
      std::chrono::duration<double, std::milli>(*timeout_seen_after).count());
  // The world's clock moves in whole substeps (1/600 s) with the remainder carried over, so a
  // step may be up to one substep longer than the two periods it is clamped to; on both ends of
  // the interval that is two substeps (measured: 0.230 s against 0.2333 under load).
  const double slack_s = kMaxStep_s + 2.0 * kSubstep_s + 1e-6;
  EXPECT_LE(stop_after_s, kDeadline_s + slack_s);
  EXPECT_GE(stop_after_s, kDeadline_s - slack_s);

  // From then on the hand stays where it stopped, short of the target, with the fault set.
  const Eigen::Vector3d stopped =
      hand(*at_timeout, robot::HandSide::kRight).world_T_wrist.translation();
  EXPECT_GT((stopped - target.translation()).norm(), 0.1);
  int after = 0;
  for (const robot::RobotState& s : states) {
    if (s.time_s <= at_timeout->time_s) continue;
    const robot::HandState& h = hand(s, robot::HandSide::kRight);
    EXPECT_LT((h.world_T_wrist.translation() - stopped).norm(), 1e-4) << "t = " << s.time_s;
    EXPECT_TRUE(h.faults & robot::kCommandTimeout);
    EXPECT_FALSE(h.moving);
    ++after;
  }
  EXPECT_GE(after, 5);
}

TEST_F(RobotDriver, ACommandedHandReachesItsTarget) {
  start(211, "reach");
  const robot::HandState& right0 = hand(first_, robot::HandSide::kRight);
  const Eigen::Isometry3d left0 = hand(first_, robot::HandSide::kLeft).world_T_wrist;
  Eigen::Isometry3d target = right0.world_T_wrist;
  target.translation() += Eigen::Vector3d(-0.05, 0.03, -0.05);
  std::optional<robot::HandState> reached;
  robot::RobotState newest = first_;
  const auto end = Clock::now() + 40s;
  while (Clock::now() < end && !reached) {
    publish(command_to(target, 0.06));  // re-sent within the deadline, as a controller does
    std::this_thread::sleep_for(100ms);
    for (auto& s : take_states()) {
      const robot::HandState& h = hand(s, robot::HandSide::kRight);
      if (h.reached && s.last_command_sequence > 0) reached = h;
      newest = std::move(s);
    }
  }
  ASSERT_TRUE(reached.has_value())
      << "not reached; wrist at "
      << hand(newest, robot::HandSide::kRight).world_T_wrist.translation().transpose();
  EXPECT_LT((reached->world_T_wrist.translation() - target.translation()).norm(), 1e-3);
  EXPECT_NEAR(reached->finger_opening_m, 0.06, 5e-4);
  EXPECT_EQ(reached->faults, robot::kNoFault);
  // The hand the commands do not name stays where it was.
  EXPECT_LT((hand(newest, robot::HandSide::kLeft).world_T_wrist.translation() - left0.translation())
                .norm(),
            1e-4);
}

TEST_F(RobotDriver, MalformedCommandsAreDroppedAndTheDriverKeepsWorking) {
  start(212, "malformed");
  const Eigen::Isometry3d start_pose = hand(first_, robot::HandSide::kRight).world_T_wrist;
  Eigen::Isometry3d far = start_pose;
  far.translation().x() -= 0.3;
  // Four kinds of bad sample, 10 of each, all aiming the hand far away.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int bad = 0;
  for (int round = 0; round < 10; ++round) {
    for (int kind = 0; kind < 4; ++kind) {
      auto msg = dds::to_robot_command_msg("sim", command_to(far, 0.08));
      papertrack_msg_HandCommand& h = msg->hands._buffer[0];
      if (kind == 0) h.world_T_wrist_target.translation_m[0] = nan;
      if (kind == 1) h.world_T_wrist_target.quaternion_wxyz[0] = 2.0;  // not a unit quaternion
      if (kind == 2) h.stiffness = 3.0;
      if (kind == 3) h.hand = 7;  // no such hand
      commands_->write(*msg);
      ++bad;
      std::this_thread::sleep_for(5ms);
    }
  }
  // None of them moved the hand.
  std::this_thread::sleep_for(1000ms);
  const auto after_bad = next_state(5s);
  ASSERT_TRUE(after_bad.has_value()) << "the driver stopped publishing";
  EXPECT_LT((hand(*after_bad, robot::HandSide::kRight).world_T_wrist.translation() -
             start_pose.translation())
                .norm(),
            1e-4);
  EXPECT_EQ(after_bad->last_command_sequence, 0u);
  // A good command afterwards is taken and carried out.
  Eigen::Isometry3d near = start_pose;
  near.translation().z() -= 0.03;
  const std::uint64_t last_bad = sequence_;
  bool reached = false;
  const auto end = Clock::now() + 30s;
  while (Clock::now() < end && !reached) {
    publish(command_to(near, 0.08));
    std::this_thread::sleep_for(100ms);
    for (const auto& s : take_states())
      reached = reached ||
                (s.last_command_sequence > last_bad && hand(s, robot::HandSide::kRight).reached);
  }
  EXPECT_TRUE(reached);
  ASSERT_TRUE(sim_->running());
  EXPECT_EQ(sim_->stop(5000ms), 0);
  const std::string err = read_text(dir_ / "sim.err");
  const std::string out = read_text(dir_ / "sim.log");
  // One warning line for the burst (a second one sums up the rest after 5 s).
  const int lines = count_of(err, "malformed RobotCommand");
  EXPECT_GE(lines, 1) << err;
  EXPECT_LE(lines, 2) << err;
  // The final line counts what was dropped: every sample that reached the driver (RobotCommand
  // keeps the newest 8, so a burst faster than the driver's steps may lose some on the way).
  const std::size_t at = out.find(" commands, ", out.find("stopped after"));
  ASSERT_NE(at, std::string::npos) << out;
  const int dropped = std::stoi(out.substr(at + 11));
  EXPECT_GE(dropped, 8) << out;
  EXPECT_LE(dropped, bad) << out;
}

TEST_F(RobotDriver, ASyntheticCaptureFilmsTheRobotWorld) {
  start(213, "capture");
  // papertrack-capture renders the WorldState the robot world publishes, as it does a scenario's.
  process::SpawnOptions options;
  options.argv = {CAPTURE_PROGRAM, "--camera", "cam0",     "--source", "synthetic", "--rate", "5",
                  "--domain",      "213",      "--config", loopback()};
  options.stdout_path = dir_ / "capture.log";
  options.stderr_path = dir_ / "capture.err";
  capture_.emplace(process::ChildProcess::spawn(options));
  dds::Topic<dds::Paper2DMsg> topic(*participant_);
  dds::Reader<dds::Paper2DMsg> reader(*participant_, topic);
  std::size_t most = 0;
  const auto end = Clock::now() + 40s;
  while (Clock::now() < end && most < 25) {
    reader.take_all([&](const dds::Paper2DMsg& m, const dds::SampleInfo&) {
      most = std::max(most, dds::to_detected_markers(m).size());
    });
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_GE(most, 25u) << "markers in one frame of cam0; " << read_text(dir_ / "capture.err");
}

}  // namespace
}  // namespace papertrack
