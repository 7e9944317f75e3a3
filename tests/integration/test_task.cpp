// papertrack-task against the scripted pick-up world (support/scripted_pickup.hpp) over real DDS
// on loopback: the test plays the world (publishes Paper3D and RobotState, moves the hands after
// the RobotCommands it takes, keeping the driver's command deadline) and reads TaskState. Every
// process a test starts is a ChildProcess (stopped by its destructor, also when an assertion
// fails). Domain ids 200-209, one per test.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "papertrack/dds/convert_paper3d.hpp"
#include "papertrack/dds/convert_robot.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/process/child_process.hpp"
#include "papertrack/robot/command_deadline.hpp"
#include "support/dds_test.hpp"
#include "support/run_program.hpp"
#include "support/scratch.hpp"
#include "support/scripted_pickup.hpp"

namespace {

using namespace std::chrono_literals;
using namespace papertrack;
using papertrack::testing::scratch_dir;
using papertrack::testing::ScriptedWorld;
using process::ChildProcess;
using robot::HandSide;

const std::string kRobot = "robot";

std::string loopback_config() {
  return std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/dds/loopback.xml";
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// papertrack-task in `domain` with `extra` flags, its output in dir/task-<tag>.{out,err}.
ChildProcess start_task(int domain, const std::filesystem::path& dir, const std::string& tag,
                        const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv = {
      TASK_PROGRAM, "--domain", std::to_string(domain), "--config", loopback_config(),
      "--robot",    kRobot,     "--status-period",      "1",        "--stats"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return ChildProcess::spawn({argv,
                              {{"CYCLONEDDS_URI", ""}},
                              dir / ("task-" + tag + ".out"),
                              dir / ("task-" + tag + ".err")});
}

/// The world's side of the DDS link, stepped in real time on Cyclone's clock (the clock of
/// capture times, which papertrack-task compares Paper3D's data time with).
class WorldLink {
 public:
  explicit WorldLink(int domain)
      : domain_(papertrack::testing::loopback_domain(domain)),
        participant_(domain_, "test_task world"),
        paper3d_topic_(participant_),
        robot_state_topic_(participant_),
        command_topic_(participant_),
        task_state_topic_(participant_),
        paper3d_writer_(participant_, paper3d_topic_),
        robot_state_writer_(participant_, robot_state_topic_),
        command_reader_(participant_, command_topic_),
        // Deeper than the writer's keep-last 1, so that no transition is lost between two takes.
        task_state_reader_(participant_, task_state_topic_, dds::qos::task_state().keep_last(64)) {
    world.now = now_s();
    world.next_paper_s = world.now;
  }

  static double now_s() { return dds::to_seconds(dds::now_ns()); }

  /// One step of the world: commands taken (the deadline kept), hands moved, samples written.
  void step() {
    const double now = now_s();
    const double dt = std::min(0.05, now - world.now);
    world.now = now;
    command_reader_.take_all([&](const dds::RobotCommandMsg& m, const dds::SampleInfo&) {
      const robot::RobotCommand command = dds::to_robot_command(m);
      world.apply(command);
      deadline.command_arrived(now);
      last_command_s = now;
      world.robot.last_command_sequence = command.sequence_number;
      ++commands;
    });
    // The driver's rule: no command within the deadline, the hands stop where they are.
    const bool live = deadline.live(now);
    if (!live && world.robot_moves && deadline.expired(now) && !stopped_at_s) stopped_at_s = now;
    world.robot_moves = live && moves;
    for (robot::HandState& h : world.robot.hands)
      h.faults = deadline.expired(now) ? robot::kCommandTimeout : robot::kNoFault;
    if (script) script(*this);
    world.advance(dt);
    if (auto paper = world.paper_due()) paper3d_writer_.write(*dds::to_paper3d(*paper));
    if (robot_on) {
      world.robot.time_s = now;
      robot_state_writer_.write(*dds::to_robot_state_msg(kRobot, world.robot));
    }
    task_state_reader_.take_all([&](const dds::TaskStateMsg& m, const dds::SampleInfo& info) {
      task_states.push_back({dds::to_task_state(m), info.publication});
    });
  }

  /// Steps at 100 Hz until `done` or `timeout`; true when done.
  bool run_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      step();
      if (done()) return true;
      std::this_thread::sleep_for(10ms);
    }
    return false;
  }
  /// Until a TaskState whose path contains `path` arrived (after the first `from` samples).
  bool run_until_state(const std::string& path, std::chrono::milliseconds timeout,
                       std::size_t from = 0) {
    return run_until([&] { return find_state(path, from) != nullptr; }, timeout);
  }
  const robot::TaskState* find_state(const std::string& path, std::size_t from = 0) const {
    for (std::size_t i = from; i < task_states.size(); ++i)
      if (robot::path_string(task_states[i].state).find(path) != std::string::npos)
        return &task_states[i].state;
    return nullptr;
  }
  /// The TaskStates that report a transition (time_in_state 0... or a new transition count), in
  /// order: the heartbeats that repeat the current state are left out.
  std::vector<robot::TaskState> transitions(std::size_t from = 0) const {
    std::vector<robot::TaskState> out;
    for (std::size_t i = from; i < task_states.size(); ++i) {
      const robot::TaskState& s = task_states[i].state;
      if (out.empty() || s.transitions != out.back().transitions ||
          task_states[i].writer != task_states[i - 1].writer)
        out.push_back(s);
    }
    return out;
  }
  static std::vector<std::string> paths(const std::vector<robot::TaskState>& states) {
    std::vector<std::string> out;
    for (const auto& s : states)
      out.push_back(robot::path_string(s));
    return out;
  }

  struct Received {
    robot::TaskState state;
    dds_instance_handle_t writer = 0;
  };

  ScriptedWorld world;
  robot::CommandDeadline deadline{0.3};
  std::optional<double> last_command_s, stopped_at_s;
  bool moves = true;     // the test's switch on top of the deadline
  bool robot_on = true;  // RobotState written
  std::uint64_t commands = 0;
  std::vector<Received> task_states;
  std::function<void(WorldLink&)> script;

  dds::Writer<dds::Paper3DMsg>& paper3d_writer() { return paper3d_writer_; }
  dds::Writer<dds::RobotStateMsg>& robot_state_writer() { return robot_state_writer_; }

 private:
  std::shared_ptr<dds::Domain> domain_;
  dds::Participant participant_;
  dds::Topic<dds::Paper3DMsg> paper3d_topic_;
  dds::Topic<dds::RobotStateMsg> robot_state_topic_;
  dds::Topic<dds::RobotCommandMsg> command_topic_;
  dds::Topic<dds::TaskStateMsg> task_state_topic_;
  dds::Writer<dds::Paper3DMsg> paper3d_writer_;
  dds::Writer<dds::RobotStateMsg> robot_state_writer_;
  dds::Reader<dds::RobotCommandMsg> command_reader_;
  dds::Reader<dds::TaskStateMsg> task_state_reader_;
};

/// "reaction Paper3D taken to handled: p50 X us p99 Y us (N); to RobotCommand written: ..."
struct Reaction {
  double p50_us = -1, p99_us = -1;
  int count = 0;
};
std::vector<Reaction> reactions(const std::string& out) {
  std::vector<Reaction> r;
  const std::regex number(R"(p50 (\d+) us p99 (\d+) us \((\d+)\))");
  const auto line_start = out.find("papertrack-task: reaction");
  if (line_start == std::string::npos) return r;
  const std::string line = out.substr(line_start, out.find('\n', line_start) - line_start);
  for (auto it = std::sregex_iterator(line.begin(), line.end(), number);
       it != std::sregex_iterator(); ++it)
    r.push_back({std::stod((*it)[1]), std::stod((*it)[2]), std::stoi((*it)[3])});
  return r;
}

TEST(TaskService, WalksThroughEveryStateToSuccessWithATaskStatePerTransition) {
  const auto dir = scratch_dir("task_success");
  WorldLink link(200);
  auto task = start_task(200, dir, "run");
  ASSERT_TRUE(link.run_until_state("succeeded", 90s))
      << read_text(dir / "task-run.out") << read_text(dir / "task-run.err");
  const auto transitions = link.transitions();
  EXPECT_EQ(WorldLink::paths(transitions), papertrack::testing::kPickupPath);
  for (std::size_t i = 0; i < transitions.size(); ++i) {
    EXPECT_EQ(transitions[i].transitions, i + 1) << "a transition without its TaskState";
    EXPECT_FALSE(transitions[i].reason.empty());
    EXPECT_EQ(transitions[i].leaf_state, transitions[i].active_path.back());
  }
  EXPECT_EQ(transitions.back().outcome, robot::TaskOutcome::kSucceeded);
  EXPECT_TRUE(link.world.hand(HandSide::kLeft).holding);
  // A late joiner (the monitor) sees the final state at once: the memory node.
  const auto echo = papertrack::testing::run_program(
      "timeout",
      {"30", MONITOR_PROGRAM, "--config", loopback_config(), "echo", "TaskState", "--json",
       "--domain", "200", "--count", "1", "--duration", "10"},
      dir);
  ASSERT_EQ(echo.exit_code, 0) << echo.err;
  const auto line = nlohmann::json::parse(echo.out.substr(0, echo.out.find('\n')));
  EXPECT_EQ(line["topic"], "TaskState");
  const auto& j = line["data"];
  EXPECT_EQ(j["task_id"], "pickup");
  EXPECT_EQ(j["leaf_state"], "succeeded");
  EXPECT_EQ(j["outcome"], "succeeded");
  EXPECT_EQ(j["active_path"].size(), 2u);
  // The commands kept coming while the task ran (re-sent every 0.1 s: 25 s of task, > 100).
  EXPECT_GT(link.commands, 100u);
  // Reaction times, measured by the service itself.
  EXPECT_EQ(task.stop(), 0);
  const std::string out = read_text(dir / "task-run.out");
  const auto r = reactions(out);
  ASSERT_EQ(r.size(), 2u) << out;
  std::printf(
      "reaction Paper3D -> handled: p50 %.0f us p99 %.0f us (%d); -> RobotCommand "
      "written: p50 %.0f us p99 %.0f us (%d)\n",
      r[0].p50_us, r[0].p99_us, r[0].count, r[1].p50_us, r[1].p99_us, r[1].count);
  EXPECT_GT(r[0].count, 100);  // every Paper3D (15 Hz)
  EXPECT_GE(r[1].count, 1);    // at least the measured bulge's pre-grasp command
  EXPECT_LT(r[0].p50_us, 2000);
  EXPECT_LT(r[1].p50_us, 2000);
}

TEST(TaskService, SheetLostRecoversAndSaysWhy) {
  const auto dir = scratch_dir("task_lost");
  WorldLink link(201);
  auto task = start_task(201, dir, "run");
  ASSERT_TRUE(link.run_until_state("bulge/lower", 30s)) << read_text(dir / "task-run.out");
  link.world.paper_on = false;  // the tracker loses the sheet
  ASSERT_TRUE(link.run_until_state("pickup/recover", 5s)) << read_text(dir / "task-run.out");
  const robot::TaskState* recover = link.find_state("pickup/recover");
  EXPECT_NE(recover->reason.find("sheet lost: Paper3D older than 0.50 s (retry 1 of 3)"),
            std::string::npos)
      << recover->reason;
  EXPECT_EQ(recover->retries, 1u);
  EXPECT_EQ(recover->outcome, robot::TaskOutcome::kRunning);
  link.world.paper_on = true;
  const std::size_t seen = link.task_states.size();
  ASSERT_TRUE(link.run_until_state("bulge/approach", 30s, seen)) << read_text(dir / "task-run.out");
  EXPECT_EQ(WorldLink::paths(link.transitions(seen)).front(), "pickup/wait_sheet");
  EXPECT_EQ(task.stop(), 0);
}

TEST(TaskService, KilledMidTaskTheHandsStopAndARestartRetreatsFirst) {
  const auto dir = scratch_dir("task_killed");
  WorldLink link(202);
  auto task = start_task(202, dir, "first");
  ASSERT_TRUE(link.run_until_state("bulge/close", 40s)) << read_text(dir / "task-first.out");
  task.signal(SIGKILL);  // all right fingertips on the sheet, the fingers starting to close
  ASSERT_TRUE(task.wait_for(2s).has_value());
  ASSERT_TRUE(link.last_command_s.has_value());
  // The hands stop within the deadline of the last command (one 10 ms step of slack; a command
  // written just before the kill may still arrive after it).
  ASSERT_TRUE(link.run_until([&] { return link.stopped_at_s.has_value(); }, 2s));
  const std::uint64_t commands = link.commands;
  EXPECT_LE(*link.stopped_at_s - *link.last_command_s, 0.3 + 0.03);
  EXPECT_GE(*link.stopped_at_s - *link.last_command_s, 0.3);
  const Eigen::Vector3d right_stopped =
      link.world.hand(HandSide::kRight).world_T_wrist.translation();
  link.run_until([] { return false; }, 500ms);
  EXPECT_EQ(link.commands, commands);  // nothing commands the robot now
  EXPECT_EQ(link.world.hand(HandSide::kRight).world_T_wrist.translation(), right_stopped);
  EXPECT_EQ(link.world.hand(HandSide::kRight).faults, robot::kCommandTimeout);
  ASSERT_TRUE(link.world.hand(HandSide::kRight).fingertips[0].in_contact);

  // A new controller starts from wait_sheet, sees a hand left at the sheet, retreats both hands
  // and starts over.
  const std::size_t seen = link.task_states.size();
  auto restarted = start_task(202, dir, "second");
  ASSERT_TRUE(link.run_until_state("bulge/approach", 40s, seen))
      << read_text(dir / "task-second.out");
  // Its first two transitions come in one event (the start, then the retreat at the first
  // RobotState, which is there at once): a reader that matches the new writer after both were
  // written gets only the newer (a memory node keeps the last sample), so the start may be
  // missing here; the retreat's count (2) says the controller started afresh from wait_sheet.
  const auto states = link.transitions(seen);
  std::vector<std::string> after = WorldLink::paths(states);
  if (!after.empty() && after.front() == "pickup/wait_sheet") {
    EXPECT_EQ(states.front().reason, "the task starts");
    EXPECT_EQ(states.front().transitions, 1u);
    after.erase(after.begin());
  }
  const std::vector<std::string> expected = {"pickup/recover", "pickup/wait_sheet",
                                             "pickup/attempt/bulge/approach"};
  ASSERT_EQ(after, expected);
  const robot::TaskState& recover = states[states.size() - 3];
  EXPECT_EQ(recover.transitions, 2u);
  EXPECT_EQ(recover.retries, 1u);
  EXPECT_NE(recover.reason.find("right hand at the sheet before an attempt"), std::string::npos)
      << recover.reason;
  EXPECT_GE(link.world.hand(HandSide::kRight).world_T_wrist.translation().z(), right_stopped.z());
  EXPECT_EQ(restarted.stop(), 0);
}

TEST(TaskService, SurvivesMalformedSamplesWithRateLimitedWarnings) {
  const auto dir = scratch_dir("task_malformed");
  WorldLink link(203);
  auto task = start_task(203, dir, "run");
  link.run_until([] { return false; }, 1s);  // matched, the start TaskState written
  ASSERT_FALSE(link.task_states.empty()) << read_text(dir / "task-run.err");
  // Ten malformed Paper3D and RobotState samples within 0.2 s.
  for (int i = 0; i < 10; ++i) {
    auto paper = dds::to_paper3d(papertrack::testing::make_paper_state(
        link.world.placement, link.world.shape, WorldLink::now_s()));
    if (i % 2 == 0)
      paper->world_T_sheet.translation_m[0] = std::numeric_limits<double>::quiet_NaN();
    else
      paper->grid_rows = 3;
    link.paper3d_writer().write(*paper);
    auto state = dds::to_robot_state_msg(kRobot, link.world.robot);
    if (i % 2 == 0)
      dds::elements(state->hands)[0].world_T_wrist.quaternion_wxyz[0] = 2.0;
    else
      state->hands._length = 1;  // well-formed, but one hand only
    link.robot_state_writer().write(*state);
    std::this_thread::sleep_for(20ms);
  }
  // Then the world as it should be: the controller goes on as if nothing happened.
  ASSERT_TRUE(link.run_until_state("bulge/lower", 30s)) << read_text(dir / "task-run.err");
  ASSERT_TRUE(task.running());
  EXPECT_EQ(task.stop(), 0);
  const std::string err = read_text(dir / "task-run.err");
  const auto lines_with = [&](const std::string& s) {
    int n = 0;
    for (std::size_t at = err.find(s); at != std::string::npos; at = err.find(s, at + 1))
      ++n;
    return n;
  };
  EXPECT_EQ(lines_with("papertrack-task: Paper3D dropped: "), 1) << err;
  EXPECT_EQ(lines_with("papertrack-task: RobotState dropped: "), 1) << err;
  EXPECT_TRUE(err.find("world_T_sheet is not finite") != std::string::npos ||
              err.find("grid") != std::string::npos)
      << err;
  const std::string out = read_text(dir / "task-run.out");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      out, m, std::regex(R"(Paper3D \d+ \(dropped (\d+)\), RobotState \d+ \(dropped (\d+)\))")))
      << out;
  EXPECT_GE(std::stoi(m[1]), 3);  // a memory reader may collapse some of the ten
  EXPECT_GE(std::stoi(m[2]), 3);
}

TEST(TaskService, WithoutASheetGivesUpRetreatsAndExitsWith3) {
  const auto dir = scratch_dir("task_gives_up");
  WorldLink link(204);
  link.world.paper_on = false;  // no tracked sheet ever
  auto task = start_task(204, dir, "run", {"--wait-timeout", "1", "--exit-when-done"});
  ASSERT_TRUE(link.run_until([&] { return !task.running(); }, 20s))
      << read_text(dir / "task-run.out");
  EXPECT_EQ(task.exit_status(), 3) << read_text(dir / "task-run.err");
  link.run_until([] { return false; }, 300ms);  // the last TaskState lands
  const auto transitions = link.transitions();
  const std::vector<std::string> expected = {"pickup/wait_sheet", "pickup/abort", "pickup/failed"};
  EXPECT_EQ(WorldLink::paths(transitions), expected);
  ASSERT_FALSE(transitions.empty());
  EXPECT_EQ(transitions.back().outcome, robot::TaskOutcome::kFailed);
  EXPECT_EQ(transitions.back().failure_cause, "no tracked still sheet within 1.00 s");
  // The abort's retreat: both hands up and open before "failed".
  for (HandSide side : {HandSide::kLeft, HandSide::kRight})
    EXPECT_GE(link.world.hand(side).world_T_wrist.translation().z(), 0.2 - 1e-3);
}

TEST(TaskService, CommandLineAndConfigurationErrorsAreOneLineWithTheirExitCodes) {
  const auto dir = scratch_dir("task_errors");
  const auto run = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {"20", TASK_PROGRAM, "--domain", "205", "--duration", "1"});
    return papertrack::testing::run_program("timeout", args, dir);
  };
  auto r = run({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("Usage: papertrack-task"), std::string::npos);
  r = run({"--bogus"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run({"--still-window", "soon"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--still-window"), std::string::npos) << r.err;
  r = run({"--robot", ""});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run({"--config", (dir / "none.xml").string()});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  r = run({});  // runs for its --duration, exit 0
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("stopped in pickup/wait_sheet"), std::string::npos) << r.out;
}

}  // namespace
