#include "papertrack/trials/pickup_trial.hpp"

#include <deque>
#include <stdexcept>
#include <utility>

#include "papertrack/estimation/from_detections.hpp"
#include "papertrack/evaluation/true_paper_state.hpp"
#include "papertrack/robot_sim/robot_world.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "papertrack/stats/cpu_time.hpp"
#include "papertrack/tracking/tracker.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"

namespace papertrack::trials {
namespace {

void check(const TrialOptions& o) {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0))
      throw std::invalid_argument(std::string("pick-up trial: ") + name + " must be > 0");
  };
  positive(o.camera_rate_hz, "camera_rate_hz");
  positive(o.robot_rate_hz, "robot_rate_hz");
  positive(o.step_s, "step_s");
  positive(o.max_world_s, "max_world_s");
  if (!(o.paper_latency_s >= 0) || !(o.judge_grace_s >= 0))
    throw std::invalid_argument("pick-up trial: latency and grace must be >= 0");
}

/// The cameras, detector and tracker of a tracked trial. Each camera films in its own phase (as
/// the services' free-running cameras do) and every frame is one model update, as the modeller
/// makes one per arriving frame: the physics model advances a fixed time per update.
class TrackedCameras {
 public:
  TrackedCameras(const geometry::CameraRig& rig, const markers::SheetLayout& layout,
                 models::ModelKind model, const models::ModelOptions& model_options,
                 double camera_rate_hz, bool exposure, std::uint32_t seed)
      : rig_(rig),
        renderer_(layout),
        detectors_(rig.size()),
        tracker_(rig.cameras(), layout, tracker_options(model, model_options, camera_rate_hz)),
        seen_(rig.size(), 0),
        exposure_(exposure),
        seed_(seed) {}

  /// Camera `c` films the world at its time (its `frame`-th frame), detects, and the tracker
  /// takes it in; returns the model's state.
  const models::PaperState& film(std::size_t c, const sim::WorldState& world, std::uint64_t frame) {
    const geometry::PinholeCamera& camera = rig_[c];
    const std::uint32_t seed = sim::synthetic_frame_seed(seed_, camera.id(), frame);
    cv::Mat image;
    if (exposure_) {
      const sim::Exposure e = sim::plan_live_exposure(recent_, world, camera, effects_);
      image = renderer_.render_exposure(e.sub_frames, camera, e.effects, seed);
    } else {
      image = renderer_.render(world, camera, effects_, seed);
    }
    const auto found = detectors_[c].detect(vision::view_of(image));
    seen_[c] = static_cast<int>(found.size());
    return tracker_.deliver(c, world.time_s, estimation::pixels_from_detections(c, found));
  }
  const tracking::PaperTracker& tracker() const { return tracker_; }
  /// Markers in every camera's newest frame.
  int markers_seen() const {
    int n = 0;
    for (int s : seen_)
      n += s;
    return n;
  }

 private:
  static tracking::TrackerOptions tracker_options(models::ModelKind model,
                                                  const models::ModelOptions& model_options,
                                                  double rate_hz) {
    tracking::TrackerOptions options;
    options.model = model;
    options.model_options = model_options;
    options.max_data_age_s = 1.0 / rate_hz;  // every camera's newest frame
    return options;
  }

  const geometry::CameraRig& rig_;
  sim::MeshRenderer renderer_;
  std::vector<vision::MarkerDetector> detectors_;
  tracking::PaperTracker tracker_;
  sim::FrameEffects effects_ = sim::typical_camera_effects();
  std::vector<int> seen_;
  bool exposure_;
  sim::RecentWorld recent_;  // the world's last filmed states: the motion over an exposure
  std::uint32_t seed_;
};

bool path_contains(const robot::TaskState& state, const std::string& part) {
  return !part.empty() && robot::path_string(state).find(part) != std::string::npos;
}

}  // namespace

TrialResult run_pickup_trial(const TrialOptions& options, const geometry::CameraRig& rig,
                             const markers::SheetLayout& layout) {
  check(options);
  const double cpu_start_s = stats::thread_cpu_s();
  const markers::SheetSpec& paper = layout.spec();

  robot_sim::RobotWorldOptions world_options = options.world;
  world_options.sheet.width_mm = paper.width_mm;
  world_options.sheet.height_mm = paper.height_mm;
  const robot_sim::SheetStart start = robot_sim::random_sheet_start(
      options.seed, paper.width_mm, paper.height_mm,
      robot_sim::reachable_start_area(world_options, rig.workspace()));
  robot_sim::RobotWorld world(world_options, start);

  task::PickupConfig config = options.controller;
  config.paper = paper;
  config.right_hand = world_options.right_hand;
  config.left_hand = world_options.left_hand;
  task::PickupController controller(config);
  evaluation::PickupJudge judge(options.criterion, world_options.right_hand);
  evaluation::PickupJudge truth_judge(options.criterion, world_options.right_hand);

  std::optional<TrackedCameras> cameras;
  if (options.source == SheetSource::kTracked)
    cameras.emplace(rig, layout, options.model, options.model_options, options.camera_rate_hz,
                    options.camera_exposure, options.seed);

  TrialResult result;
  result.seed = options.seed;
  result.start = robot_sim::start_pose(start, paper.width_mm, paper.height_mm);
  result.curled = start.bend.has_value();

  // Paper3D in flight: (arrival time, state).
  std::deque<std::pair<double, models::PaperState>> in_flight;
  std::optional<models::PaperState>
      model;  // the newest tracked state (judged); none for the oracle
  const double camera_period_s = 1.0 / options.camera_rate_hz;
  const double robot_period_s = 1.0 / options.robot_rate_hz;
  double next_frame_s = 0.0, next_robot_s = 0.0;
  std::uint64_t round = 0, frame = 0;
  long markers_total = 0;
  int markers_now = 0;
  std::optional<double> controller_done_s;

  const auto take_controller_output = [&](double now_s) {
    for (task::TaskTransition& t : controller.take_transitions()) {
      if (path_contains(t.state, options.stop_at_state)) result.reached_stop_state = true;
      result.transitions.push_back(std::move(t));
    }
    while (const auto command = controller.take_command())
      world.apply(*command, now_s);
  };

  while (true) {
    const double now_s = world.time_s();
    if (cameras) {
      // Camera c's frame k is due at (k + c / n) camera periods.
      std::optional<sim::WorldState> scene;
      while (now_s >= next_frame_s) {
        const std::size_t c = static_cast<std::size_t>(frame % rig.size());
        if (!scene) scene = world.world_state();
        model = cameras->film(c, *scene, frame / rig.size());
        in_flight.emplace_back(now_s + options.paper_latency_s, *model);
        ++frame;
        next_frame_s =
            static_cast<double>(frame) * camera_period_s / static_cast<double>(rig.size());
        if (c + 1 == rig.size()) {
          markers_now = cameras->markers_seen();
          markers_total += markers_now;
          ++round;
        }
      }
    } else if (now_s >= next_frame_s) {
      next_frame_s += camera_period_s;
      in_flight.emplace_back(now_s + options.paper_latency_s,
                             evaluation::true_paper_state(world.sheet_mesh(), layout, now_s));
      ++round;
    }
    while (!in_flight.empty() && in_flight.front().first <= now_s) {
      controller.on_paper(in_flight.front().second, now_s);
      in_flight.pop_front();
      take_controller_output(now_s);
    }
    const robot::RobotState robot_state = world.robot_state();
    if (now_s >= next_robot_s) {
      next_robot_s += robot_period_s;
      controller.on_robot(robot_state, now_s);
      take_controller_output(now_s);
    }
    controller.on_tick(now_s);
    take_controller_output(now_s);

    const sim::SheetMesh truth = world.sheet_mesh();
    judge.add({now_s, &truth, &robot_state, model ? &*model : nullptr}, layout);
    truth_judge.add({now_s, &truth, &robot_state, nullptr}, layout);

    const robot::TaskState& state = controller.state();
    if (judge.verdict().success || result.reached_stop_state) break;
    if (state.outcome == robot::TaskOutcome::kFailed) break;
    if (state.outcome == robot::TaskOutcome::kSucceeded) {
      if (!controller_done_s) controller_done_s = now_s;
      if (now_s - *controller_done_s > options.judge_grace_s) break;
    }
    if (now_s >= options.max_world_s) break;
    world.step(options.step_s);
    if (options.observe)
      options.observe({world, controller, model ? &*model : nullptr, markers_now,
                       cameras ? &cameras->tracker() : nullptr});
  }

  const robot::TaskState& state = controller.state();
  result.verdict = judge.verdict();
  result.success = judge.verdict().success;
  result.truth_success = truth_judge.verdict().success;
  result.time_to_success_s = result.success ? judge.verdict().success_time_s : 0.0;
  result.final_state = robot::path_string(state);
  result.retries = state.retries;
  result.outcome = state.outcome;
  result.world_s = world.time_s();
  if (!result.success && !result.reached_stop_state) {
    if (state.outcome == robot::TaskOutcome::kFailed)
      result.cause = "controller failed: " + state.failure_cause;
    else if (state.outcome == robot::TaskOutcome::kSucceeded)
      result.cause = "controller succeeded but the judge did not: " + judge.failure_summary();
    else
      result.cause = "timeout in " + result.final_state + ": " + judge.failure_summary();
  }
  if (round > 0 && cameras)
    result.mean_markers_seen = static_cast<double>(markers_total) / static_cast<double>(round);
  result.cpu_s = stats::thread_cpu_s() - cpu_start_s;
  return result;
}

}  // namespace papertrack::trials
