#include "demo.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "demo_observers.hpp"
#include "demo_options.hpp"
#include "demo_pictures.hpp"
#include "demo_plan.hpp"
#include "demo_report.hpp"
#include "demo_security.hpp"
#include "papertrack/dds/shutdown.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/waitset.hpp"
#include "papertrack/process/supervisor.hpp"
#include "papertrack/robot/task_state.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "service_support.hpp"

namespace papertrack::demo {
namespace {

namespace fs = std::filesystem;

/// What both demos share: the rig and layout, the demo's DDS participant and loop, the
/// supervised services.
struct DemoSystem {
  explicit DemoSystem(const DemoOptions& options)
      : rig(service::load_rig(options.rig_folder)),
        layout(service::load_layout(std::nullopt)),
        participant(
            dds::Participant::create(options.dds_for("demo").domain_config(), "papertrack demo")),
        subscriber(participant, options.dds.partitions),
        loop(participant),
        shutdown(loop),  // before any child: Ctrl-C always stops them
        supervisor_options(logs_in(options.out)),
        supervisor(demo_services(options, rig), supervisor_options) {}

  static process::SupervisorOptions logs_in(const fs::path& out) {
    process::SupervisorOptions o;
    o.log_dir = out / "logs";
    fs::create_directories(o.log_dir);
    return o;
  }
  /// Stops the services, keeping their last status and CPU figures.
  RunFacts stop(double ran_s) {
    supervisor.poll();
    RunFacts facts;
    facts.ran_s = ran_s;
    facts.interrupted = shutdown.received();
    facts.services = supervisor.status();
    facts.cpu_line = cpu_per_service(facts.services, ran_s);
    supervisor.stop();
    loop.stop();
    return facts;
  }

  geometry::CameraRig rig;
  markers::SheetLayout layout;
  dds::Participant participant;
  dds::Subscriber subscriber;
  dds::WaitsetLoop loop;
  dds::SignalShutdown shutdown;
  process::SupervisorOptions supervisor_options;
  process::Supervisor supervisor;
  DemoClock clock;
};

void print_events(process::Supervisor& supervisor) {
  for (const auto& event : supervisor.poll())
    std::printf("papertrack demo: %s\n", event.c_str());
}

int run_tracking(const DemoOptions& options) {
  DemoSystem system(options);
  PipelineObserver pipeline(system.participant, system.subscriber, system.rig, system.clock);
  pipeline.attach(system.loop);
  std::printf(
      "papertrack demo: %s world (seed %u), %zu cameras at %s Hz, %s model, DDS domain %d "
      "(%s), %g s; logs in %s\n",
      options.scenario.c_str(), options.seed, system.rig.size(), options.rate_hz.c_str(),
      options.model.c_str(), options.dds.domain_id,
      options.dds_for("demo").domain_config().description.c_str(), options.duration_s,
      system.supervisor_options.log_dir.string().c_str());
  std::fflush(stdout);
  system.supervisor.start();
  system.clock.restart();

  PipelineStats& stats = pipeline.stats();
  evaluation::ErrorAccumulator accuracy;
  StatusLine status;
  system.loop.every(std::chrono::seconds(1), [&] {
    print_events(system.supervisor);
    const auto error = current_model_error(stats, system.layout, options.preload);
    if (error) accuracy.add(*error);
    const std::string line = status.tracking(stats, system.clock.seconds(), error);
    if (!options.quiet) {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    }
  });
  system.loop.run_for(service::period_of(options.duration_s));
  const double stale_s =
      stats.model ? static_cast<double>(dds::now_ns() - stats.model->arrival_ns) * 1e-9 : 1e9;
  const RunFacts run = system.stop(system.clock.seconds());

  const auto final_error = current_model_error(stats, system.layout, options.preload);
  print_tracking_summary(stats, run, final_error, accuracy, options.preload);
  bool every_camera = true;
  for (const auto& [id, t] : stats.cameras)
    every_camera = every_camera && t.samples > 0;

  if (!stats.worlds.empty()) {
    sim::MeshRenderer renderer(system.layout);
    const fs::path cameras_png = options.out / "cameras.png";
    const int found =
        write_camera_mosaic(stats.worlds.back().second, system.rig, renderer, cameras_png);
    std::printf("  pictures: %s (the %zu views, %d markers detected)", cameras_png.c_str(),
                system.rig.size(), found);
    if (stats.model && options.preload == 0) {
      const sim::WorldState* truth = stats.world_for(stats.model->data_time_ns);
      if (!stats.model->state.surface.nodes_m.empty() && truth != nullptr) {
        const fs::path model_png = options.out / "model_vs_truth.png";
        write_model_picture(*truth, stats.model->state, system.layout, renderer, options.model,
                            model_png);
        std::printf(", %s", model_png.c_str());
      }
    }
    std::printf("\n");
  }

  const bool tracked = stats.model && stale_s < 1.0;
  if (!every_camera || !tracked) {
    std::fprintf(stderr, "papertrack demo: the pipeline did not track: %s (see %s)\n",
                 !every_camera  ? "a camera delivered nothing"
                 : !stats.model ? "no Paper3D arrived"
                                : "no Paper3D in the last second",
                 system.supervisor_options.log_dir.c_str());
    return 1;
  }
  return 0;
}

/// The world time the demo keeps judging after the controller says it succeeded: the judge's
/// hold (2 s) may end a little after the controller's. At most this long on the wall clock (a
/// world that stopped).
constexpr double kJudgeGrace_s = 2.5;
constexpr double kJudgeGraceWall_s = 15.0;

int run_pickup(const DemoOptions& options) {
  DemoSystem system(options);
  PipelineObserver pipeline(system.participant, system.subscriber, system.rig, system.clock);
  PickupObserver pickup(system.participant, system.subscriber, system.layout, kPickupRobotId,
                        pipeline, system.clock);
  pipeline.attach(system.loop);
  pickup.attach(system.loop);
  std::printf(
      "papertrack demo --task pickup: robot world (seed %u), %zu cameras at %s Hz, %s model, "
      "papertrack-task, DDS domain %d (%s), at most %g s; logs in %s\n",
      options.seed, system.rig.size(), options.rate_hz.c_str(), options.model.c_str(),
      options.dds.domain_id, options.dds_for("demo").domain_config().description.c_str(),
      options.duration_s, system.supervisor_options.log_dir.string().c_str());
  std::fflush(stdout);
  system.supervisor.start();
  system.clock.restart();

  // The end: the judge's success, the stop state, the controller's end (after a grace when it
  // says succeeded), or the time limit.
  std::optional<PickupEnd> end;
  std::optional<double> task_ended_s;
  double task_ended_world_s = 0.0;
  system.loop.every(std::chrono::milliseconds(100), [&] {
    const PickupStats& s = pickup.stats();
    const double now_s = system.clock.seconds();
    if (pickup.judge().verdict().success) {
      end = PickupEnd::kJudgeSuccess;
    } else if (options.stop_after_state && entered_state(s, *options.stop_after_state)) {
      end = PickupEnd::kStopState;
    } else {
      const bool task_done = s.task && s.task->outcome != robot::TaskOutcome::kRunning;
      bool task_exited = false;
      for (const auto& service : system.supervisor.status())
        if (service.name == "task" && !service.running && service.last_exit) task_exited = true;
      if ((task_done || task_exited) && !task_ended_s) {
        task_ended_s = now_s;
        task_ended_world_s = s.newest_world_s;
      }
      const bool succeeded = s.task && s.task->outcome == robot::TaskOutcome::kSucceeded;
      if (task_ended_s && (!succeeded || s.newest_world_s - task_ended_world_s >= kJudgeGrace_s ||
                           now_s - *task_ended_s >= kJudgeGraceWall_s))
        end = PickupEnd::kTaskEnded;
    }
    if (end) system.loop.stop();
  });
  StatusLine status;
  system.loop.every(std::chrono::seconds(1), [&] {
    print_events(system.supervisor);
    const std::string line =
        status.pickup(pipeline.stats(), pickup.stats(), pickup.judge(), system.clock.seconds(),
                      current_model_error(pipeline.stats(), system.layout, 0));
    if (!options.quiet) {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    }
  });
  system.loop.run_for(service::period_of(options.duration_s));
  const double wall_s = system.clock.seconds();
  const RunFacts run = system.stop(wall_s);
  if (!end) end = run.interrupted ? PickupEnd::kInterrupted : PickupEnd::kTimeLimit;

  const PickupStats& s = pickup.stats();
  const PickupOutcome outcome =
      pickup_outcome(options, s, pickup.judge(), pickup.truth_judge(), *end);
  if (options.result_file)
    write_pickup_result(*options.result_file, options, outcome, s, pickup.judge(),
                        pickup.truth_judge(), wall_s);
  {
    sim::MeshRenderer renderer(system.layout);
    const fs::path filmstrip = options.out / "pickup_filmstrip.png";
    const fs::path timeline = options.out / "pickup_timeline.png";
    const int tiles = write_pickup_filmstrip(s.entries, system.rig, renderer, filmstrip);
    write_pickup_timeline(s, evaluation::PickupCriterion{}.min_lowest_m, timeline);
    std::printf("  pictures: %s (%d states), %s", filmstrip.c_str(), tiles, timeline.c_str());
    if (!pipeline.stats().worlds.empty()) {
      const fs::path cameras_png = options.out / "cameras.png";
      write_camera_mosaic(pipeline.stats().worlds.back().second, system.rig, renderer, cameras_png);
      std::printf(", %s (the last world)", cameras_png.c_str());
    }
    std::printf("; ran %.1f s, %.1f s of world\n", wall_s, s.newest_world_s);
  }
  std::printf("%s\n", pickup_final_line(options, outcome).c_str());
  return outcome.success ? 0 : 1;
}

}  // namespace

int run_demo(const cli::Args& args) {
  DemoOptions options = parse_demo_options(args);
  fs::create_directories(options.out);
  if (options.secure) options.secure_dir = prepare_security(options);
  return options.task == DemoTask::kPickup ? run_pickup(options) : run_tracking(options);
}

}  // namespace papertrack::demo
