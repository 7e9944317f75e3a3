#pragma once
// What `papertrack demo` prints and writes as its result: the status line once per second, the
// tracking demo's summary, the pick-up's one final line and its --result JSON.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "demo_observers.hpp"
#include "demo_options.hpp"
#include "papertrack/evaluation/model_error.hpp"
#include "papertrack/evaluation/pickup_judge.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/process/supervisor.hpp"

namespace papertrack::demo {

/// The newest model against the world its data shows (none: no model, no world, or the cameras
/// replay preloaded frames).
std::optional<evaluation::ModelError> current_model_error(const PipelineStats& stats,
                                                          const markers::SheetLayout& layout,
                                                          int preload);

/// The period's figures (frame rates, markers, model rate, latency) and ends the period.
class StatusLine {
 public:
  /// "[ 3.0 s] cam0 15.0 fps 24 mk | ... | model  14.9 Hz, latency ..."
  std::string tracking(PipelineStats& stats, double demo_s,
                       const std::optional<evaluation::ModelError>& error);
  /// "[ 3.0 s] world 1.2 s | pickup/attempt/bulge/lower 0.8 s | 96 markers | model 14.9 Hz,
  /// 1.2 mm RMS | judge: ..."
  std::string pickup(PipelineStats& stats, const PickupStats& pickup,
                     const evaluation::PickupJudge& judge, double demo_s,
                     const std::optional<evaluation::ModelError>& error);

 private:
  double period_s(double demo_s);
  void end_period(PipelineStats& stats);
  double last_s_ = 0.0;
};

/// The services at the end of a run.
struct RunFacts {
  double ran_s = 0.0;
  bool interrupted = false;
  std::vector<process::ServiceStatus> services;
  std::string cpu_line;  // CPU per service over its life, percent of one core
};

/// CPU per running service over `ran_s`, e.g. "sim 40 %, capture-cam0 35 %".
std::string cpu_per_service(const std::vector<process::ServiceStatus>& services, double ran_s);

/// The tracking demo's summary (cameras, services, model, latency, accuracy) on stdout.
void print_tracking_summary(const PipelineStats& stats, const RunFacts& run,
                            const std::optional<evaluation::ModelError>& final_error,
                            const evaluation::ErrorAccumulator& accuracy, int preload);

/// How the pick-up ended.
struct PickupOutcome {
  bool success = false;
  std::optional<double> time_to_success_s;  // world time from the controller's start
  std::string cause;                        // why not ("" on success)
  std::string final_state;                  // the newest TaskState's path
  std::uint32_t retries = 0;
  int attempts = 0;  // attempts begun (entries of the bulge's approach)
  bool reached_stop_state = false;
};

/// Why the demo stopped, beside what the controller and the judge say.
enum class PickupEnd { kJudgeSuccess, kStopState, kTaskEnded, kTimeLimit, kInterrupted };

PickupOutcome pickup_outcome(const DemoOptions& options, const PickupStats& pickup,
                             const evaluation::PickupJudge& judge,
                             const evaluation::PickupJudge& truth_judge, PickupEnd end);
/// "pickup: success in 41.2 s (seed 3, model physics)" or "pickup: failed: <cause> (...)".
std::string pickup_final_line(const DemoOptions& options, const PickupOutcome& outcome);
/// The --result file: {"seed", "model", "success", "time_to_success_s", "cause", "final_state",
/// "retries", "attempts", "wall_s", "best_hold_s", "worst_model_rms_mm", "truth_success",
/// "truth_best_hold_s", "truth_time_to_success_s", "controller_outcome", "states", ...}.
void write_pickup_result(const std::filesystem::path& file, const DemoOptions& options,
                         const PickupOutcome& outcome, const PickupStats& pickup,
                         const evaluation::PickupJudge& judge,
                         const evaluation::PickupJudge& truth_judge, double wall_s);

/// True when the task's path has entered `state` or a state inside it.
bool entered_state(const PickupStats& pickup, const std::string& state);

}  // namespace papertrack::demo
