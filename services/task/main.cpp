// papertrack-task: the pick-up task controller (docs/services/task.md). Reads the tracked sheet
// (Paper3D) and the robot (RobotState), runs task::PickupController, and writes its commands
// (RobotCommand) and its state (TaskState: one sample per transition, and the current state
// again whenever nothing changed for --state-period, so that a late joiner and the monitor see
// it). A timer drives the controller's ticks (timeouts, coordinated motions, the re-sent command).
//
// A malformed sample is dropped with a one-line warning (at most one per second per topic).
// The reaction time (Paper3D taken to its RobotCommand written) is measured here and reported on
// the status line and, with --stats, at exit.
//
// Exit codes: 0 stopped (signal or --duration; with --exit-when-done: the task succeeded),
// 1 runtime failure (a bad layout or DDS configuration), 2 usage error, 3 with --exit-when-done:
// the task failed (TaskState says why).

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "papertrack/cli/args.hpp"
#include "papertrack/dds/convert_paper3d.hpp"
#include "papertrack/dds/convert_robot.hpp"
#include "papertrack/dds/shutdown.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/dds/waitset.hpp"
#include "papertrack/robot/robot_clock.hpp"
#include "papertrack/stats/percentile.hpp"
#include "papertrack/task/pickup_controller.hpp"
#include "service_support.hpp"

namespace {

using namespace papertrack;

constexpr const char* kUsage =
    "Usage: papertrack-task [--robot ID] [--task ID] [--layout FILE] [--domain N] [--config FILE]\n"
    "                       [--partition P] [--tick-rate HZ] [--state-period S]\n"
    "                       [--stale-after S] [--still-window S] [--still-translation M]\n"
    "                       [--min-bulge M] [--lift-height M] [--hold S] [--max-retries N]\n"
    "                       [--wait-timeout S] [--duration S] [--status-period S] [--stats]\n"
    "                       [--exit-when-done] [--clock wall|robot]\n"
    "Picks the tracked sheet up with two hands (docs/task.md): reads Paper3D and RobotState,\n"
    "writes RobotCommand and TaskState.\n"
    "  --robot ID            the robot to command (RobotCommand/RobotState key, default robot)\n"
    "  --task ID             this task's TaskState key (default pickup)\n"
    "  --layout FILE         the sheet's layout.json (default the A4 5 x 6 sheet)\n"
    "  --domain N            DDS domain id, 0..232 (default 0)\n"
    "  --config FILE         Cyclone DDS configuration (default $CYCLONEDDS_URI, else the\n"
    "                        built-in loopback configuration: nothing leaves the machine)\n"
    "  --partition P         subscribe and publish in DDS partition P\n"
    "  --tick-rate HZ        the controller's timer (default 20)\n"
    "  --state-period S      TaskState again after S seconds without a transition (default 1)\n"
    "  --stale-after S       Paper3D older than this: sheet lost (default 0.5)\n"
    "  --still-window S      the sheet must be still this long before an attempt (default 0.5)\n"
    "  --still-translation M ... moving at most M metres meanwhile (default 0.003)\n"
    "  --min-bulge M         a lower bulge is too small to pinch (default 0.015)\n"
    "  --lift-height M       the pinch this high when lifted (default 0.42)\n"
    "  --hold S              hold the lifted sheet this long for success (default 2)\n"
    "  --max-retries N       attempts repeated after a recoverable failure (default 3)\n"
    "  --wait-timeout S      give up without a tracked still sheet after S (default 20)\n"
    "  --duration S          stop after S seconds (default: run until stopped)\n"
    "  --status-period S     a status line on stdout every S seconds (default 5; 0: none)\n"
    "  --stats               the reaction times' percentiles at exit\n"
    "  --exit-when-done      exit when the task ended: 0 succeeded, 3 failed\n"
    "  --clock wall|robot    the controller's clock: this host's (default), or the robot's\n"
    "                        (RobotState time, carried forward between states): timeouts then\n"
    "                        follow a simulated world that steps slower than real time\n";

/// Everything the command line says, parsed once.
struct TaskOptions {
  service::DdsFlags dds;
  std::string robot_id = "robot";
  std::string task_id = "pickup";
  task::PickupConfig pickup;
  double tick_rate_hz = 20.0;
  double state_period_s = 1.0;
  double duration_s = 0.0;  // 0: until stopped
  double status_period_s = 5.0;
  bool stats = false;
  bool exit_when_done = false;
  bool robot_clock = false;  // --clock robot
};

TaskOptions parse_options(const cli::Args& args) {
  if (!args.positional().empty())
    throw cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
  TaskOptions o;
  o.dds = service::dds_flags(args);
  o.robot_id = args.value("--robot").value_or(o.robot_id);
  o.task_id = args.value("--task").value_or(o.task_id);
  if (o.robot_id.empty() || o.robot_id.size() > 63 || o.task_id.empty() || o.task_id.size() > 63)
    throw cli::UsageError("--robot and --task take 1 to 63 characters");
  task::PickupConfig& p = o.pickup;
  p.paper = service::load_layout(args.value("--layout")).spec();
  p.stale_after_s = args.number("--stale-after", p.stale_after_s, 0.05, 10.0);
  p.fresh_within_s = std::min(p.fresh_within_s, p.stale_after_s);
  p.still_window_s = args.number("--still-window", p.still_window_s, 0.0, 10.0);
  p.still_translation_m = args.number("--still-translation", p.still_translation_m, 0.0, 0.1);
  p.min_bulge_height_m = args.number("--min-bulge", p.min_bulge_height_m, 0.0, 0.2);
  p.lift_height_m = args.number("--lift-height", p.lift_height_m, 0.05, 1.0);
  p.hold_s = args.number("--hold", p.hold_s, 0.0, 60.0);
  p.max_retries = args.integer("--max-retries", p.max_retries, 0, 100);
  p.wait_sheet_timeout_s = args.number("--wait-timeout", p.wait_sheet_timeout_s, 0.1, 1e6);
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(e.what());
  }
  o.tick_rate_hz = args.number("--tick-rate", o.tick_rate_hz, 10.0, 1000.0);
  o.state_period_s = args.number("--state-period", o.state_period_s, 0.05, 3600.0);
  o.duration_s = args.number("--duration", 0.0, 0.0, 1e9);
  o.status_period_s = args.number("--status-period", o.status_period_s, 0.0, 3600.0);
  o.stats = args.has("--stats");
  o.exit_when_done = args.has("--exit-when-done");
  const std::string clock = args.value("--clock").value_or("wall");
  if (clock != "wall" && clock != "robot")
    throw cli::UsageError("--clock takes wall or robot, not '" + clock + "'");
  o.robot_clock = clock == "robot";
  return o;
}

/// One line on stderr per topic and second at most; the lines held back are counted in the next.
class DropWarning {
 public:
  explicit DropWarning(const char* topic) : topic_(topic) {}
  void drop(const std::string& why) {
    ++dropped_;
    const auto now = std::chrono::steady_clock::now();
    if (last_ && now - *last_ < std::chrono::seconds(1)) {
      ++held_back_;
      return;
    }
    last_ = now;
    std::fprintf(stderr, "papertrack-task: %s dropped: %s", topic_, why.c_str());
    if (held_back_ > 0) std::fprintf(stderr, " (and %llu more)", held_back_);
    std::fputc('\n', stderr);
    held_back_ = 0;
  }
  unsigned long long dropped() const { return dropped_; }

 private:
  const char* topic_;
  std::optional<std::chrono::steady_clock::time_point> last_;
  unsigned long long dropped_ = 0, held_back_ = 0;
};

/// Reaction times in microseconds: the status period's and, with --stats, the whole run's.
struct Reactions {
  std::vector<double> period_us, all_us;
  bool keep_all = false;
  void add(double us) {
    period_us.push_back(us);
    if (keep_all && all_us.size() < 1'000'000) all_us.push_back(us);
  }
  static std::string summary(const std::vector<double>& us) {
    if (us.empty()) return "none";
    char text[96];
    std::snprintf(text, sizeof text, "p50 %.0f us p99 %.0f us (%zu)", stats::percentile(us, 0.5),
                  stats::percentile(us, 0.99), us.size());
    return text;
  }
};

int run(const TaskOptions& options) {
  task::PickupController controller(options.pickup);

  dds::Participant participant =
      dds::Participant::create(options.dds.domain_config(), "papertrack-task");
  dds::Publisher publisher(participant, options.dds.partitions);
  dds::Subscriber subscriber(participant, options.dds.partitions);
  dds::Topic<dds::Paper3DMsg> paper3d_topic(participant);
  dds::Topic<dds::RobotStateMsg> robot_state_topic(participant);
  dds::Topic<dds::RobotCommandMsg> command_topic(participant);
  dds::Topic<dds::TaskStateMsg> task_state_topic(participant);
  dds::Reader<dds::Paper3DMsg> paper3d_reader(subscriber, paper3d_topic);
  dds::Reader<dds::RobotStateMsg> robot_state_reader(subscriber, robot_state_topic);
  dds::Writer<dds::RobotCommandMsg> command_writer(publisher, command_topic);
  dds::Writer<dds::TaskStateMsg> task_state_writer(publisher, task_state_topic);
  std::printf("papertrack-task: task %s, robot %s, DDS domain %d (%s)\n", options.task_id.c_str(),
              options.robot_id.c_str(), options.dds.domain_id,
              options.dds.domain_config().description.c_str());
  std::fflush(stdout);

  DropWarning paper_drops("Paper3D"), robot_drops("RobotState");
  Reactions paper_to_command, paper_handled;  // Paper3D taken -> its command / all its writes
  paper_to_command.keep_all = paper_handled.keep_all = options.stats;
  std::uint64_t commands = 0, papers = 0, robot_states = 0, states_written = 0;
  auto last_state_write = std::chrono::steady_clock::now();
  dds::WaitsetLoop loop(participant);

  const auto write_state = [&](const robot::TaskState& state) {
    task_state_writer.write(*dds::to_task_state_msg(options.task_id, state));
    last_state_write = std::chrono::steady_clock::now();
    ++states_written;
  };
  // What the controller produced for the last event: its command first (the reaction), then its
  // transitions. When a command was written, the time just after (Cyclone's clock, ns).
  const auto flush = [&] {
    std::optional<std::int64_t> commanded_ns;
    if (const auto command = controller.take_command()) {
      command_writer.write(*dds::to_robot_command_msg(options.robot_id, *command));
      commanded_ns = dds::now_ns();
      ++commands;
    }
    for (const task::TaskTransition& t : controller.take_transitions()) {
      write_state(t.state);
      std::printf("papertrack-task: %s <- %s after %.2f s: %s\n",
                  robot::path_string(t.state).c_str(),
                  t.from_path.empty() ? "(start)" : t.from_path.c_str(), t.time_in_previous_s,
                  t.state.reason.c_str());
      std::fflush(stdout);
    }
    if (options.exit_when_done && controller.state().outcome != robot::TaskOutcome::kRunning)
      loop.stop();
    return commanded_ns;
  };
  // The controller's time: this host's DDS clock, or with --clock robot the robot's.
  robot::RobotClock robot_clock;
  const auto controller_s = [&](double local_s) {
    return options.robot_clock ? robot_clock.now(local_s) : local_s;
  };
  const auto now_s = [&] { return controller_s(dds::to_seconds(dds::now_ns())); };

  loop.on_data(paper3d_reader, [&](const dds::Paper3DMsg& message, const dds::SampleInfo& info) {
    if (const auto why = dds::why_malformed(message)) return paper_drops.drop(*why);
    ++papers;
    models::PaperState paper = dds::to_paper_state(message);
    if (options.robot_clock) paper.data_time_s = robot_clock.to_robot(paper.data_time_s);
    controller.on_paper(paper, controller_s(dds::to_seconds(info.arrival_ns)));
    const auto commanded_ns = flush();
    const auto us_since_arrival = [&](std::int64_t ns) {
      return static_cast<double>(ns - info.arrival_ns) * 1e-3;
    };
    paper_handled.add(us_since_arrival(dds::now_ns()));
    if (commanded_ns) paper_to_command.add(us_since_arrival(*commanded_ns));
  });
  loop.on_data(
      robot_state_reader, [&](const dds::RobotStateMsg& message, const dds::SampleInfo& info) {
        if (dds::text(message.robot_id) != options.robot_id) return;  // another robot's
        if (const auto why = dds::why_malformed(message)) return robot_drops.drop(*why);
        try {
          const robot::RobotState state = dds::to_robot_state(message);
          const double arrival_s = dds::to_seconds(info.arrival_ns);
          if (options.robot_clock) robot_clock.on_state(state.time_s, arrival_s);
          controller.on_robot(state, controller_s(arrival_s));
        } catch (const std::invalid_argument& e) {  // well-formed, but not the two hands it needs
          return robot_drops.drop(e.what());
        }
        ++robot_states;
        flush();
      });
  loop.every(service::period_of(1.0 / options.tick_rate_hz), [&] {
    controller.on_tick(now_s());
    flush();
    if (std::chrono::steady_clock::now() - last_state_write >=
        service::period_of(options.state_period_s))
      write_state(controller.state());
  });
  auto last_status = std::chrono::steady_clock::now();
  std::uint64_t period_papers = 0;
  if (options.status_period_s > 0)
    loop.every(service::period_of(options.status_period_s), [&] {
      const auto now = std::chrono::steady_clock::now();
      const double since_s = std::chrono::duration<double>(now - last_status).count();
      last_status = now;
      const robot::TaskState& s = controller.state();
      std::printf(
          "papertrack-task: %s %.1f s, %s, retries %u; %.1f Paper3D/s, %llu commands; reaction "
          "%s, to command %s; dropped Paper3D %llu, RobotState %llu\n",
          robot::path_string(s).c_str(), s.time_in_state_s, robot::to_string(s.outcome), s.retries,
          static_cast<double>(papers - period_papers) / since_s,
          static_cast<unsigned long long>(commands),
          Reactions::summary(paper_handled.period_us).c_str(),
          Reactions::summary(paper_to_command.period_us).c_str(), paper_drops.dropped(),
          robot_drops.dropped());
      std::fflush(stdout);
      period_papers = papers;
      paper_handled.period_us.clear();
      paper_to_command.period_us.clear();
    });

  dds::SignalShutdown shutdown(loop);
  if (options.duration_s > 0)
    loop.run_for(service::period_of(options.duration_s));
  else
    loop.run();

  const robot::TaskState& s = controller.state();
  std::printf(
      "papertrack-task: stopped in %s (%s%s%s); %llu commands, %llu TaskState, Paper3D "
      "%llu (dropped %llu), RobotState %llu (dropped %llu)\n",
      robot::path_string(s).c_str(), robot::to_string(s.outcome),
      s.failure_cause.empty() ? "" : ": ", s.failure_cause.c_str(),
      static_cast<unsigned long long>(commands), static_cast<unsigned long long>(states_written),
      static_cast<unsigned long long>(papers), paper_drops.dropped(),
      static_cast<unsigned long long>(robot_states), robot_drops.dropped());
  if (options.stats)
    std::printf(
        "papertrack-task: reaction Paper3D taken to handled: %s; to RobotCommand written: "
        "%s\n",
        Reactions::summary(paper_handled.all_us).c_str(),
        Reactions::summary(paper_to_command.all_us).c_str());
  if (options.exit_when_done && s.outcome == robot::TaskOutcome::kFailed) return 3;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("papertrack-task", [&] {
    const cli::Args args(
        argc, argv,
        {"--robot", "--task", "--layout", "--domain", "--config", "--partition", "--tick-rate",
         "--state-period", "--stale-after", "--still-window", "--still-translation", "--min-bulge",
         "--lift-height", "--hold", "--max-retries", "--wait-timeout", "--duration",
         "--status-period", "--clock"},
        {"--stats", "--exit-when-done"});
    if (args.help()) {
      std::cout << kUsage;
      return 0;
    }
    return run(parse_options(args));
  });
}
