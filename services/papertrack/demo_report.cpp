#include "demo_report.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "papertrack/robot/task_state.hpp"
#include "papertrack/stats/percentile.hpp"

namespace papertrack::demo {
namespace {

std::string format(const char* fmt, auto... values) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, fmt, values...);
  return buffer;
}

/// Model updates per second over the period.
double model_rate_hz(const PipelineStats& stats, double period_s) {
  if (!stats.period_has_update) return 0.0;
  return static_cast<double>(stats.last_update - stats.period_first_update) / period_s;
}

bool path_within(const std::string& path, const std::string& state) {
  return path == state ||
         (path.size() > state.size() && path.rfind(state, 0) == 0 && path[state.size()] == '/');
}

}  // namespace

std::optional<evaluation::ModelError> current_model_error(const PipelineStats& stats,
                                                          const markers::SheetLayout& layout,
                                                          int preload) {
  if (!stats.model || preload > 0) return std::nullopt;
  const sim::WorldState* truth = stats.world_for(stats.model->data_time_ns);
  if (truth == nullptr) return std::nullopt;
  const models::PaperState& state = stats.model->state;
  if (state.surface.nodes_m.empty()) return std::nullopt;
  try {
    return evaluation::model_error(state, truth->sheet, layout);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// ---- StatusLine

double StatusLine::period_s(double demo_s) {
  const double dt = std::max(demo_s - last_s_, 1e-3);
  last_s_ = demo_s;
  return dt;
}

void StatusLine::end_period(PipelineStats& stats) {
  for (auto& [id, t] : stats.cameras)
    t.period_start_frame = t.last_frame;
  stats.period_latencies_ms.clear();
  stats.period_first_update = stats.last_update;
}

std::string StatusLine::tracking(PipelineStats& stats, double demo_s,
                                 const std::optional<evaluation::ModelError>& error) {
  const double dt = period_s(demo_s);
  std::string line = format("[%4.1f s]", demo_s);
  for (const auto& [id, t] : stats.cameras) {
    const double fps =
        t.period_started ? static_cast<double>(t.last_frame - t.period_start_frame) / dt : 0.0;
    line += format(" %s %4.1f fps %2d mk |", id.c_str(), fps, t.markers);
  }
  const double model_hz = model_rate_hz(stats, dt);
  line += format(" model %5.1f Hz", model_hz);
  const auto& latencies = stats.period_latencies_ms;
  if (!latencies.empty())
    line += format(", latency %5.1f ms (p50) %5.1f ms (max)", stats::percentile(latencies, 0.5),
                   *std::max_element(latencies.begin(), latencies.end()));
  if (error) line += format(", surface error %.1f mm RMS", error->surface_rms_mm);
  end_period(stats);
  return line;
}

std::string StatusLine::pickup(PipelineStats& stats, const PickupStats& pickup,
                               const evaluation::PickupJudge& judge, double demo_s,
                               const std::optional<evaluation::ModelError>& error) {
  const double dt = period_s(demo_s);
  std::string line = format("[%4.1f s] world %5.1f s |", demo_s, pickup.newest_world_s);
  if (pickup.task)
    line += format(" %s %.1f s |", robot::path_string(*pickup.task).c_str(),
                   pickup.task->time_in_state_s);
  else
    line += " (no TaskState yet) |";
  line += format(" %3d markers |", stats.markers_seen());
  const double model_hz = model_rate_hz(stats, dt);
  line += format(" model %4.1f Hz", model_hz);
  if (error) line += format(", %.1f mm RMS", error->surface_rms_mm);
  line += " |";
  const evaluation::PickupVerdict& v = judge.verdict();
  if (v.success)
    line += " judge: success";
  else if (!pickup.judged.empty())
    line += format(" judge: lowest %.0f mm, %s", pickup.judged.back().lowest_m * 1e3,
                   v.not_held_because.empty() ? format("held %.1f s", v.best_hold_s).c_str()
                                              : ("not held: " + v.not_held_because).c_str());
  else
    line += " judge: no world yet";
  end_period(stats);
  return line;
}

// ---- the tracking summary

std::string cpu_per_service(const std::vector<process::ServiceStatus>& services, double ran_s) {
  std::string line;
  for (const auto& s : services) {
    if (!s.running) continue;
    if (const auto cpu = process::cpu_time_s(s.pid))
      line +=
          format("%s%s %.0f %%", line.empty() ? "" : ", ", s.name.c_str(), 100.0 * *cpu / ran_s);
  }
  return line;
}

void print_tracking_summary(const PipelineStats& stats, const RunFacts& run,
                            const std::optional<evaluation::ModelError>& final_error,
                            const evaluation::ErrorAccumulator& accuracy, int preload) {
  std::printf("papertrack demo: ran %.1f s%s\n", run.ran_s,
              run.interrupted ? " (interrupted)" : "");
  for (const auto& [id, t] : stats.cameras) {
    const double frames = t.first_frame ? static_cast<double>(t.last_frame - *t.first_frame) : 0.0;
    const double span_s = t.last_arrival_s - t.first_arrival_s;
    std::printf(
        "  %s: %llu frames received, %.1f frames/s from its first frame at %.1f s, %d "
        "markers in the last\n",
        id.c_str(), static_cast<unsigned long long>(t.samples), span_s > 0 ? frames / span_s : 0.0,
        t.first_arrival_s, t.markers);
  }
  for (const auto& s : run.services)
    if (s.restarts > 0 || !s.running)
      std::printf("  service %s: %s, %d restarts\n", s.name.c_str(), s.running ? "running" : "down",
                  s.restarts);
  const auto& lat = stats.latencies_ms;
  if (stats.first_paper3d_s)
    std::printf(
        "  model: %llu updates, first after %.1f s; end-to-end latency capture -> "
        "Paper3D p50 %.1f ms, p90 %.1f ms, p99 %.1f ms, max %.1f ms over %zu frames (%.2f per "
        "update)\n",
        static_cast<unsigned long long>(stats.last_update), *stats.first_paper3d_s,
        stats::percentile(lat, 0.5), stats::percentile(lat, 0.9), stats::percentile(lat, 0.99),
        lat.empty() ? 0.0 : *std::max_element(lat.begin(), lat.end()), lat.size(),
        stats.initialised_samples > 0
            ? static_cast<double>(lat.size()) / static_cast<double>(stats.initialised_samples)
            : 0.0);
  if (!stats.detection_leg_ms.empty())
    std::printf(
        "  latency by leg: capture -> Paper2D (detection, transport) p50 %.1f ms, p99 %.1f ms; "
        "Paper2D -> Paper3D (fusion, model, transport) p50 %.1f ms, p99 %.1f ms\n",
        stats::percentile(stats.detection_leg_ms, 0.5),
        stats::percentile(stats.detection_leg_ms, 0.99), stats::percentile(stats.model_leg_ms, 0.5),
        stats::percentile(stats.model_leg_ms, 0.99));
  if (!run.cpu_line.empty())
    std::printf("  CPU per service (%% of one core): %s\n", run.cpu_line.c_str());
  if (final_error) {
    const auto& e = *final_error;
    std::printf(
        "  accuracy vs ground truth (last update): surface %.2f mm RMS (max %.2f), marker "
        "centres %.2f mm RMS (%d seen, %d hidden), normals %.2f deg RMS, edges %.2f %% "
        "RMS\n",
        e.surface_rms_mm, e.surface_max_mm, e.center_rms_mm, e.seen_markers, e.hidden_markers,
        e.marker_normal_rms_deg, e.edge_rms_percent);
  }
  if (preload > 0)
    std::printf("  accuracy: not judged (the cameras replay their first %d frames)\n", preload);
  if (accuracy.frames > 0) {
    const auto s = accuracy.summary();
    std::printf(
        "  accuracy over the run (%d samples, 1 per second): surface %.2f mm RMS (max "
        "%.2f)\n",
        accuracy.frames, s.surface_rms_mm, s.surface_max_mm);
  }
}

// ---- the pick-up's outcome

bool entered_state(const PickupStats& pickup, const std::string& state) {
  for (const StateEntry& e : pickup.entries)
    if (path_within(robot::path_string(e.state), state)) return true;
  return false;
}

PickupOutcome pickup_outcome(const DemoOptions& options, const PickupStats& pickup,
                             const evaluation::PickupJudge& judge,
                             const evaluation::PickupJudge& truth_judge, PickupEnd end) {
  PickupOutcome o;
  const evaluation::PickupVerdict& v = judge.verdict();
  if (pickup.task) {
    o.final_state = robot::path_string(*pickup.task);
    o.retries = pickup.task->retries;
  }
  for (const StateEntry& e : pickup.entries)
    if (robot::path_string(e.state) == "pickup/attempt/bulge/approach") ++o.attempts;
  const std::optional<double> start_s = pickup.task_start_world_s();
  if (options.stop_after_state) {
    o.reached_stop_state = entered_state(pickup, *options.stop_after_state);
    o.success = o.reached_stop_state || v.success;
    if (o.success) {
      for (const StateEntry& e : pickup.entries)
        if (path_within(robot::path_string(e.state), *options.stop_after_state) && start_s) {
          o.time_to_success_s = e.world_s - *start_s;
          break;
        }
      if (v.success && start_s) o.time_to_success_s = v.success_time_s - *start_s;
      return o;
    }
  } else {
    o.success = v.success;
    if (o.success) {
      if (start_s) o.time_to_success_s = v.success_time_s - *start_s;
      return o;
    }
  }
  // Why not: the end, the controller's word, the judge's.
  std::string cause;
  switch (end) {
    case PickupEnd::kTimeLimit:
      cause = format("time limit of %.0f s reached", options.duration_s);
      break;
    case PickupEnd::kInterrupted:
      cause = "interrupted";
      break;
    default:
      break;
  }
  auto add = [&](const std::string& part) {
    if (part.empty()) return;
    cause += (cause.empty() ? "" : "; ") + part;
  };
  if (options.stop_after_state) add("never entered " + *options.stop_after_state);
  if (!pickup.task) {
    add("no TaskState from the controller");
  } else if (pickup.task->outcome == robot::TaskOutcome::kFailed) {
    add("controller: " +
        (pickup.task->failure_cause.empty() ? pickup.task->reason : pickup.task->failure_cause));
  } else if (pickup.task->outcome == robot::TaskOutcome::kSucceeded) {
    add("controller says succeeded, the judge does not");
  } else {
    add("controller in " + o.final_state + " (" + pickup.task->reason + ")");
  }
  add("judge: " + judge.failure_summary());
  if (truth_judge.verdict().success) add("the true sheet alone was held: the tracked model failed");
  o.cause = cause;
  return o;
}

std::string pickup_final_line(const DemoOptions& options, const PickupOutcome& outcome) {
  const std::string run = format("(seed %u, model %s)", options.seed, options.model.c_str());
  if (!outcome.success) return "pickup: failed: " + outcome.cause + " " + run;
  const std::string what = options.stop_after_state && outcome.reached_stop_state
                               ? "reached " + *options.stop_after_state
                               : std::string("success");
  if (outcome.time_to_success_s)
    return "pickup: " + what + format(" in %.1f s ", *outcome.time_to_success_s) + run;
  return "pickup: " + what + " " + run;
}

void write_pickup_result(const std::filesystem::path& file, const DemoOptions& options,
                         const PickupOutcome& outcome, const PickupStats& pickup,
                         const evaluation::PickupJudge& judge,
                         const evaluation::PickupJudge& truth_judge, double wall_s) {
  const evaluation::PickupVerdict& v = judge.verdict();
  nlohmann::json j;
  j["seed"] = options.seed;
  j["model"] = options.model;
  j["success"] = outcome.success;
  j["time_to_success_s"] =
      outcome.time_to_success_s ? nlohmann::json(*outcome.time_to_success_s) : nlohmann::json();
  j["cause"] = outcome.cause;
  j["final_state"] = outcome.final_state;
  j["retries"] = outcome.retries;
  j["attempts"] = outcome.attempts;
  j["wall_s"] = wall_s;
  j["best_hold_s"] = v.best_hold_s;
  j["worst_model_rms_mm"] = v.worst_model_rms_mm;
  j["truth_success"] = truth_judge.verdict().success;
  j["truth_best_hold_s"] = truth_judge.verdict().best_hold_s;
  const std::optional<double> start = pickup.task_start_world_s();
  j["truth_time_to_success_s"] = truth_judge.verdict().success && start
                                     ? nlohmann::json(truth_judge.verdict().success_time_s - *start)
                                     : nlohmann::json();
  j["controller_outcome"] =
      pickup.task ? std::string(robot::to_string(pickup.task->outcome)) : std::string("none");
  j["stop_after_state"] =
      options.stop_after_state ? nlohmann::json(*options.stop_after_state) : nlohmann::json();
  // Every state entered (as seen: a memory-node TaskState keeps only the newest, so two
  // transitions in one event may show as one), with its world time since the start.
  const double start_s = start.value_or(0.0);
  nlohmann::json states = nlohmann::json::array();
  for (const StateEntry& e : pickup.entries)
    states.push_back(
        {{"state", robot::path_string(e.state)},
         {"world_s", e.world_s - start_s},
         {"reason", e.state.reason},
         {"model_rms_mm", e.model_rms_mm ? nlohmann::json(*e.model_rms_mm) : nlohmann::json()}});
  j["states"] = states;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  std::ofstream out(file);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error(file.string() + ": cannot write");
}

}  // namespace papertrack::demo
