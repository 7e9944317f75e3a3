#pragma once
// One pick-up trial in one process, faster than real time (docs/pickup.md): the same world
// (robot_sim::RobotWorld), cameras (sim::MeshRenderer with the cameras' effects), detector,
// tracker and controller (task::PickupController) as the services, on the world's own clock:
//
//   world --15 Hz per camera, in turn--> rendered frame -> detector -> tracker (one update per
//         frame, as the modeller) --latency--> controller
//   world --30 Hz--> RobotState -----------------------------------------> controller
//   controller -> RobotCommand -> world;  world + RobotState + model -> evaluation::PickupJudge
//
// With SheetSource::kOracle the controller gets the true sheet (evaluation::true_paper_state)
// instead of the tracked one, so that failures of tracking and of control can be told apart;
// the model's accuracy is then not judged.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "papertrack/evaluation/pickup_judge.hpp"
#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/make_model.hpp"
#include "papertrack/models/paper_model.hpp"
#include "papertrack/robot_sim/sheet_start.hpp"
#include "papertrack/task/pickup_controller.hpp"
#include "papertrack/tracking/tracker.hpp"

namespace papertrack::trials {

enum class SheetSource : std::uint8_t {
  kTracked,  // rendered cameras -> detector -> tracker (TrialOptions::model)
  kOracle,   // the true sheet
};

struct TrialOptions {
  std::uint32_t seed = 1;  // the sheet's start (robot_sim::random_sheet_start) and camera noise
  SheetSource source = SheetSource::kTracked;
  models::ModelKind model = models::ModelKind::kPhysics;
  models::ModelOptions model_options;  // the tracker's (tracking::TrackerOptions::model_options)
  double camera_rate_hz = 15.0;
  /// The cameras integrate their exposure and blur by depth (sim::plan_exposure, the rig's
  /// optics: 10 ms, f/2, focused on the table), the sheet's and hands' motion taken from the
  /// world's last two filmed states (sim::RecentWorld), as the live services' cameras do; false
  /// films instants in perfect focus (before issue 15).
  bool camera_exposure = true;
  /// Capture to the controller's Paper3D arrival: rendering, detection, DDS and the model, as the
  /// services take (docs/benchmarks.md: capture to Paper3D p50 40-70 ms).
  double paper_latency_s = 0.06;
  double robot_rate_hz = 30.0;  // RobotState to the controller (papertrack-sim run --robot)
  double step_s = 1.0 / 60.0;   // world steps (each of RobotWorld's fixed substeps)
  double max_world_s = 120.0;   // a trial that has not ended by then fails ("timeout")
  /// After the controller reports success, the judge gets this long to agree (the hold).
  double judge_grace_s = 3.0;
  /// End the trial as soon as the controller enters a state whose path contains this (for
  /// short runs such as the closed-loop test); "" runs to the end.
  std::string stop_at_state;
  evaluation::PickupCriterion criterion;
  task::PickupConfig controller;       // its paper is set from the layout
  robot_sim::RobotWorldOptions world;  // its sheet size is set from the layout
  /// What an observer sees after every world step (for pictures and diagnostics).
  struct Moment {
    const robot_sim::RobotWorld& world;
    const task::PickupController& controller;
    const models::PaperState* model;        // the newest tracked state; null for the oracle
    int markers_seen;                       // over all cameras in the newest round
    const tracking::PaperTracker* tracker;  // its last poses and rays; null for the oracle
  };
  std::function<void(const Moment&)> observe;  // may be empty
};

struct TrialResult {
  std::uint32_t seed = 0;
  robot_sim::StartPose start;
  bool curled = false;
  bool success = false;  // the judge's verdict
  /// The same judge without the model's condition: the hands picked the true sheet up, whatever
  /// the tracking showed meanwhile (tells tracking failures from control failures).
  bool truth_success = false;
  double time_to_success_s = 0.0;  // world time from the start to the judge's success
  std::string cause;               // why it failed ("" on success)
  std::string final_state;         // the controller's path at the end
  std::uint32_t retries = 0;
  robot::TaskOutcome outcome = robot::TaskOutcome::kRunning;
  bool reached_stop_state = false;  // TrialOptions::stop_at_state was entered
  double world_s = 0.0;             // world time simulated
  double cpu_s = 0.0;               // this thread's CPU time for the trial
  evaluation::PickupVerdict verdict;
  double mean_markers_seen = 0.0;                 // per camera round, tracked trials only
  std::vector<task::TaskTransition> transitions;  // the controller's, in order
};

/// Runs one trial. Throws std::invalid_argument for bad options (and what the parts throw for
/// theirs); never for what happens in the trial, which the result reports.
TrialResult run_pickup_trial(const TrialOptions& options, const geometry::CameraRig& rig,
                             const markers::SheetLayout& layout);

}  // namespace papertrack::trials
