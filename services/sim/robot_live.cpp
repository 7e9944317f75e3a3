#include "robot_live.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include "pacer.hpp"
#include "papertrack/dds/convert_robot.hpp"
#include "papertrack/dds/convert_world_state.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/process/stop_signal.hpp"
#include "papertrack/robot_sim/sheet_start.hpp"
#include "papertrack/stats/cpu_time.hpp"
#include "service_support.hpp"
#include "sim_flags.hpp"

namespace papertrack::sim_tool {
namespace {

using Clock = std::chrono::steady_clock;

/// One warning line for a burst of malformed commands: the first at once, the rest summed up at
/// most once per period, so that a faulty controller cannot flood the log.
class DropWarning {
 public:
  explicit DropWarning(double period_s) : period_s_(period_s) {}

  void dropped(const std::string& reason, Clock::time_point now) {
    ++total_;
    ++pending_;
    newest_reason_ = reason;
    flush(now);
  }
  /// Prints the pending count when the period since the last line has passed.
  void flush(Clock::time_point now) {
    if (pending_ == 0) return;
    if (printed_ && std::chrono::duration<double>(now - last_).count() < period_s_) return;
    std::fprintf(stderr,
                 "papertrack-sim run: dropped %llu malformed RobotCommand sample%s (%llu in all): "
                 "%s\n",
                 static_cast<unsigned long long>(pending_), pending_ == 1 ? "" : "s",
                 static_cast<unsigned long long>(total_), newest_reason_.c_str());
    std::fflush(stderr);
    pending_ = 0;
    printed_ = true;
    last_ = now;
  }
  std::uint64_t total() const { return total_; }

 private:
  double period_s_;
  std::uint64_t total_ = 0, pending_ = 0;
  std::string newest_reason_;
  bool printed_ = false;
  Clock::time_point last_{};
};

robot_sim::SheetStart start_from_flags(const cli::Args& args, const markers::SheetLayout& layout,
                                       const geometry::CameraRig& rig,
                                       const robot_sim::RobotWorldOptions& options) {
  const double w = layout.spec().width_mm, h = layout.spec().height_mm;
  const bool given = args.has("--sheet-x") || args.has("--sheet-y") ||
                     args.has("--sheet-yaw-deg") || args.has("--curl");
  if (args.has("--seed")) {
    if (given)
      throw cli::UsageError(
          "--seed draws the sheet's start: not with --sheet-x, --sheet-y, "
          "--sheet-yaw-deg or --curl");
    const auto seed =
        static_cast<std::uint32_t>(args.integer("--seed", 1, 0, std::numeric_limits<int>::max()));
    return robot_sim::random_sheet_start(seed, w, h,
                                         robot_sim::reachable_start_area(options, rig.workspace()));
  }
  const double x =
      args.number("--sheet-x", 0.0, options.workspace_min_m.x(), options.workspace_max_m.x());
  const double y =
      args.number("--sheet-y", 0.0, options.workspace_min_m.y(), options.workspace_max_m.y());
  const double yaw_deg = args.number("--sheet-yaw-deg", 0.0, -360.0, 360.0);
  const double curl_mm = args.number("--curl", 0.0, 0.0, 0.5 * h);
  return robot_sim::sheet_start(w, h, x, y, yaw_deg * std::numbers::pi / 180.0, curl_mm);
}

}  // namespace

int run_robot(const cli::Args& args) {
  if (args.positional().size() > 1)
    throw cli::UsageError("unexpected argument '" + args.positional()[1] + "'");
  reject_flags(args, "run --robot",
               {"--scenario", "--hands", "--hide", "--loop", "--out", "--frames", "--fps", "--time",
                "--camera", "--scale", "--columns", "--detections", "--noise"});
  const double rate_hz = args.number("--rate", 30.0, 1.0, 1000.0);
  const double duration_s = args.number("--duration", 0.0, 0.0, 1e9);
  const double status_period_s = args.number("--status-period", 5.0, 0.0, 3600.0);
  const std::string robot_id = args.value("--robot-id").value_or("sim");
  if (robot_id.empty() || robot_id.size() > 63)
    throw cli::UsageError("--robot-id needs 1..63 characters");
  const service::DdsFlags flags = service::dds_flags(args);
  const markers::SheetLayout layout = service::load_layout(args.value("--layout"));
  const geometry::CameraRig rig = service::load_rig(args.value("--rig"));

  robot_sim::RobotWorldOptions options;
  options.sheet.width_mm = layout.spec().width_mm;
  options.sheet.height_mm = layout.spec().height_mm;
  const robot_sim::SheetStart start = start_from_flags(args, layout, rig, options);
  robot_sim::RobotWorld world(options, start);
  const sim::SheetMesh first = world.sheet_mesh();
  if (first.nodes_m.size() > dds::kMaxNodes)
    throw std::runtime_error("the robot world's sheet mesh (" + std::to_string(first.cols) + "x" +
                             std::to_string(first.rows) + ") does not fit the WorldState topic");

  process::StopSignal stop;
  dds::Participant participant = dds::Participant::create(flags.domain_config(), "papertrack-sim");
  dds::Publisher publisher(participant, flags.partitions);
  dds::Subscriber subscriber(participant, flags.partitions);
  dds::Topic<dds::WorldStateMsg> world_topic(participant);
  dds::Topic<dds::RobotStateMsg> state_topic(participant);
  dds::Topic<dds::RobotCommandMsg> command_topic(participant);
  dds::Writer<dds::WorldStateMsg> world_writer(publisher, world_topic);
  dds::Writer<dds::RobotStateMsg> state_writer(publisher, state_topic);
  dds::Reader<dds::RobotCommandMsg> command_reader(subscriber, command_topic);

  const robot_sim::StartPose pose = robot_sim::start_pose(start, first.width_mm, first.height_mm);
  std::printf(
      "papertrack-sim run: robot %s, sheet %dx%d nodes at (%.3f, %.3f) m, yaw %.1f deg%s, %g "
      "steps/s -> DDS domain %d (%s)\n",
      robot_id.c_str(), first.cols, first.rows, pose.x_m, pose.y_m,
      pose.yaw_rad * 180.0 / std::numbers::pi, start.bend ? ", curled" : "", rate_hz,
      flags.domain_id, flags.domain_config().description.c_str());
  std::fflush(stdout);

  // RobotState's clock: the world's time from the DDS clock at start (equal to it while the
  // world keeps up with real time; behind it when the machine cannot step that fast).
  const double epoch_s = dds::to_seconds(dds::now_ns());
  const auto start_wall = Clock::now();
  const double period_s = 1.0 / rate_hz;
  DropWarning warning(5.0);
  Pacer pacer(start_wall, rate_hz);
  auto last_step = start_wall, last_status = start_wall;
  std::uint64_t step = 0, commands = 0, period_steps = 0;
  double period_world_s = 0.0, period_cpu_start_s = stats::thread_cpu_s();
  while (!stop.requested()) {
    const auto now = Clock::now();
    const double t_s = std::chrono::duration<double>(now - start_wall).count();
    if (duration_s > 0 && t_s >= duration_s) break;

    // Every command in arrival order: each replaces the targets of the hands it names, so the
    // newest one for each hand wins.
    command_reader.take_all([&](const dds::RobotCommandMsg& msg, const dds::SampleInfo&) {
      if (std::string_view(msg.robot_id) != robot_id) return;  // another robot's
      if (const auto why = dds::why_malformed(msg)) {
        warning.dropped(*why, now);
        return;
      }
      try {
        world.apply(dds::to_robot_command(msg), world.time_s());
        ++commands;
      } catch (const std::invalid_argument& e) {
        warning.dropped(e.what(), now);
      }
    });
    warning.flush(now);

    // Real time, but never more than two periods at once: a loaded machine slows the world down
    // instead of making each step longer than the last.
    const double dt_s =
        std::min(std::chrono::duration<double>(now - last_step).count(), 2.0 * period_s);
    last_step = now;
    if (dt_s > 0) world.step(dt_s);
    period_world_s += dt_s;

    robot::RobotState state = world.robot_state();
    state.time_s += epoch_s;
    const std::int64_t stamp_ns = static_cast<std::int64_t>(state.time_s * 1e9);
    world_writer.write(*dds::to_world_state(world.world_state(), step, state.hands), stamp_ns);
    state_writer.write(*dds::to_robot_state_msg(robot_id, state), stamp_ns);
    ++step;
    ++period_steps;
    if (status_period_s > 0 &&
        now - last_status >= std::chrono::duration<double>(status_period_s)) {
      const double since_s = std::chrono::duration<double>(now - last_status).count();
      const double cpu_s = stats::thread_cpu_s() - period_cpu_start_s;
      std::printf(
          "papertrack-sim run: t = %.1f s, world %.1f s (%.2fx real time, %.2f s CPU per world "
          "s), %.1f steps/s, %llu commands, %llu dropped, %u command writers\n",
          t_s, world.time_s(), period_world_s / since_s,
          period_world_s > 0 ? cpu_s / period_world_s : 0.0,
          static_cast<double>(period_steps) / since_s, static_cast<unsigned long long>(commands),
          static_cast<unsigned long long>(warning.total()), command_reader.matched_writers());
      std::fflush(stdout);
      period_steps = 0;
      period_world_s = 0.0;
      period_cpu_start_s = stats::thread_cpu_s();
      last_status = now;
    }
    pacer.wait(stop);
  }
  std::printf(
      "papertrack-sim run: stopped after %llu steps, %.1f s of world, %llu commands, %llu "
      "dropped%s\n",
      static_cast<unsigned long long>(step), world.time_s(),
      static_cast<unsigned long long>(commands), static_cast<unsigned long long>(warning.total()),
      stop.requested() ? " (signal)" : "");
  return 0;
}

}  // namespace papertrack::sim_tool
