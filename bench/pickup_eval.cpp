// The pick-up evaluation (docs/pickup.md): seeded trials of the closed loop, in one process
// faster than real time (trials::run_pickup_trial) for the tracked physics and isometric models
// and the oracle (the controller fed the true sheet), and through the real services over DDS
// (`papertrack demo --task pickup`, one run per trial). Writes the success rates, times to
// success, every failure's cause and a plot.
//
//   pickup_eval --trials 50 --dds-trials 10 --markdown docs/pickup.md --plot docs/pickup.png

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "papertrack/cli/args.hpp"
#include "papertrack/evaluation/model_error.hpp"
#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/models/isometric_model.hpp"
#include "papertrack/models/make_model.hpp"
#include "papertrack/models/surface_grid.hpp"
#include "papertrack/process/child_process.hpp"
#include "papertrack/robot/task_state.hpp"
#include "papertrack/robot_sim/robot_world.hpp"
#include "papertrack/robot_sim/sheet_start.hpp"
#include "papertrack/stats/percentile.hpp"
#include "papertrack/trials/pickup_trial.hpp"

namespace papertrack {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: pickup_eval [--trials N] [--oracle-trials N] [--sources physics,isometric,oracle]\n"
    "                   [--first-seed S]\n"
    "                   [--jobs J] [--dds-trials N] [--dds-models physics,isometric]\n"
    "                   [--papertrack PROGRAM] [--dds-domain D] [--max-world-s S]\n"
    "                   [--markdown FILE] [--plot FILE] [--out DIR]\n"
    "                   [--save-rows FILE] [--load-rows FILE,...] [--instant-cameras]\n"
    "                   [--rig DIR] [--hold-errors] [--hold-markers]\n"
    "Seeded pick-up trials: N per source in one process (seeds S..S+N-1), then N per model\n"
    "through the services over loopback DDS (papertrack demo --task pickup). In process the\n"
    "cameras integrate their 10 ms exposure and depth of field; --instant-cameras films instants\n"
    "in perfect focus (as before issue 15). --rig DIR: the cameras of this calibration folder\n"
    "(e.g. deploy/rig/pickup) instead of the default rig, in process and over DDS.\n"
    "--hold-errors: on stderr, twice a second while a tracked trial holds the sheet, the model's\n"
    "error and that of the seen and hidden markers' centres; --hold-markers adds a line per seen\n"
    "marker: its pose's source and cameras, its pose's and the model's centre error, the tilt of\n"
    "its pose, and its dots' reprojection error (px) at the true sheet and at the model.\n";

/// One trial's outcome, from either way of running it.
struct Row {
  std::string source;  // "physics", "isometric", "oracle"
  bool dds = false;
  std::uint32_t seed = 0;
  double x_m = 0, y_m = 0, yaw_deg = 0;
  bool curled = false;
  bool success = false;
  bool truth_success = false;  // picked up, judged without the model's condition
  double time_to_success_s = 0;
  std::string cause;
  std::string final_state;
  std::uint32_t retries = 0;
  double best_hold_s = 0;
  double worst_model_rms_mm = 0;
  double cost_s = 0;  // CPU s (in process) or wall s (DDS)
  double world_s = 0;
};

Row row_of(const trials::TrialResult& r, const std::string& source) {
  Row row;
  row.source = source;
  row.seed = r.seed;
  row.x_m = r.start.x_m;
  row.y_m = r.start.y_m;
  row.yaw_deg = r.start.yaw_rad * 180.0 / std::numbers::pi;
  row.curled = r.curled;
  row.success = r.success;
  row.truth_success = r.truth_success;
  row.time_to_success_s = r.time_to_success_s;
  row.cause = r.cause;
  row.final_state = r.final_state;
  row.retries = r.retries;
  row.best_hold_s = r.verdict.best_hold_s;
  row.worst_model_rms_mm = r.verdict.worst_model_rms_mm;
  row.cost_s = r.cpu_s;
  row.world_s = r.world_s;
  return row;
}

/// --hold-markers: per marker of the tracker's last update, where its pose and the model put it
/// against the true sheet, and its dots' rays' reprojection errors at the truth (the detection's
/// error) and at the model (the fit's).
void print_marker_errors(const tracking::PaperTracker& tracker, const models::PaperState& state,
                         const sim::SheetMesh& truth,
                         const std::function<const sim::SheetMesh&(std::size_t)>& filmed,
                         const markers::SheetLayout& layout) {
  const auto px_error = [](const models::DotRay& ray, const Eigen::Vector3d& point) {
    const Eigen::Vector3d v = point - ray.origin_m;
    return ray.focal_px * std::atan2(v.cross(ray.direction).norm(), v.dot(ray.direction));
  };
  std::map<int, std::pair<double, double>> truth_px2, filmed_px2, model_px2;  // sum px^2, count
  std::map<int, std::string> cameras;
  for (const models::DotRay& ray : tracker.last_rays()) {
    const double t = px_error(ray, truth.point_m(ray.paper_mm.x(), ray.paper_mm.y()));
    const double m = px_error(ray, models::surface_point_m(state.surface, ray.paper_mm));
    truth_px2[ray.marker_id].first += t * t;
    truth_px2[ray.marker_id].second += 1;
    const double f =
        px_error(ray, filmed(ray.camera_index).point_m(ray.paper_mm.x(), ray.paper_mm.y()));
    filmed_px2[ray.marker_id].first += f * f;
    filmed_px2[ray.marker_id].second += 1;
    model_px2[ray.marker_id].first += m * m;
    model_px2[ray.marker_id].second += 1;
    std::string& c = cameras[ray.marker_id];
    const std::string name = std::to_string(ray.camera_index);
    if (c.find(name) == std::string::npos) c += name;
  }
  const auto rms = [](const std::pair<double, double>& s) {
    return s.second > 0 ? std::sqrt(s.first / s.second) : 0.0;
  };
  if (const auto* iso = dynamic_cast<const models::IsometricModel*>(&tracker.model())) {
    const models::IsometricSolveStats& st = iso->last_solve();
    std::fprintf(stderr,
                 "  isometric: %s%s, %d iterations, data %.2f px RMS, %d reseeded (%d rejected), "
                 "%d nodes weakly held, %zu rays\n",
                 st.warm ? "warm" : "cold", st.support_grew ? " (support grew)" : "", st.iterations,
                 st.data_rms_px, st.markers_reseeded, st.reseeds_rejected, st.nodes_weakly_held,
                 static_cast<std::size_t>(st.rays_used));
  }
  for (const estimation::MarkerPose& pose : tracker.last_poses()) {
    const markers::PlacedMarker* placed = layout.find(pose.marker_id);
    if (placed == nullptr) continue;
    const double x = placed->center_mm.x, y = placed->center_mm.y;
    const Eigen::Vector3d true_c = truth.point_m(x, y);
    const Eigen::Vector3d true_z = -truth.front_normal(x, y);
    const double tilt_deg =
        std::acos(std::clamp(pose.world_T_marker.linear().col(2).dot(true_z), -1.0, 1.0)) * 180.0 /
        std::numbers::pi;
    double model_mm = NAN;
    for (const models::MarkerState& ms : state.markers)
      if (ms.id == pose.marker_id)
        model_mm = (ms.world_T_marker.translation() - true_c).norm() * 1e3;
    const double view_deg =
        std::acos(std::abs(
            true_z.dot((true_c - tracker.cameras()[pose.cameras_used.front()].position_world())
                           .normalized()))) *
        180.0 / std::numbers::pi;
    std::fprintf(
        stderr,
        "  marker %2d (%.0f, %.0f mm): %s cams %s (rays %s), view %.0f deg; pose %.1f mm, "
        "%.0f deg off; model %.1f mm; dots at truth %.2f px (when filmed %.2f), at model %.2f px\n",
        pose.marker_id, x, y,
        pose.source == estimation::PoseSource::kMultiView ? "multi " : "single",
        [&] {
          std::string s;
          for (std::size_t c : pose.cameras_used)
            s += std::to_string(c);
          return s;
        }()
            .c_str(),
        cameras[pose.marker_id].c_str(), view_deg, (pose.center_m() - true_c).norm() * 1e3,
        tilt_deg, model_mm, rms(truth_px2[pose.marker_id]), rms(filmed_px2[pose.marker_id]),
        rms(model_px2[pose.marker_id]));
  }
  // Markers with rays but no pose (refused by the estimator).
  for (const auto& [id, sums] : model_px2) {
    bool posed = false;
    for (const estimation::MarkerPose& pose : tracker.last_poses())
      posed = posed || pose.marker_id == id;
    if (posed) continue;
    double max_px = 0.0;
    for (const models::DotRay& ray : tracker.last_rays())
      if (ray.marker_id == id)
        max_px =
            std::max(max_px, px_error(ray, models::surface_point_m(state.surface, ray.paper_mm)));
    std::fprintf(stderr,
                 "  marker %2d: no pose, rays %s (%g): dots when filmed %.2f px, at model %.2f px "
                 "(max %.1f)\n",
                 id, cameras[id].c_str(), sums.second, rms(filmed_px2[id]), rms(sums), max_px);
  }
}

/// In-process trials of every source, `jobs` at a time.
std::vector<Row> run_in_process(const std::vector<std::string>& sources, int trials,
                                int oracle_trials, std::uint32_t first_seed, int jobs,
                                double max_world_s, bool camera_exposure, bool hold_errors,
                                bool hold_markers, const geometry::CameraRig& rig,
                                const markers::SheetLayout& layout) {
  struct Job {
    std::string source;
    std::uint32_t seed;
  };
  std::vector<Job> queue;
  for (int k = 0; k < std::max(trials, oracle_trials); ++k)
    for (const auto& s : sources)
      if (k < (s == "oracle" ? oracle_trials : trials))
        queue.push_back({s, first_seed + static_cast<std::uint32_t>(k)});
  std::vector<Row> rows(queue.size());
  std::atomic<std::size_t> next{0};
  std::mutex print;
  const auto worker = [&] {
    for (std::size_t i; (i = next++) < queue.size();) {
      trials::TrialOptions options;
      options.seed = queue[i].seed;
      options.max_world_s = max_world_s;
      options.camera_exposure = camera_exposure;
      if (queue[i].source == "oracle") {
        options.source = trials::SheetSource::kOracle;
      } else {
        options.model = *models::model_kind_from_name(queue[i].source);
      }
      // --hold-errors: what the tracked model got wrong while the sheet was held, twice a second.
      double next_report_s = 0.0;
      // The true sheets of the last few world steps, to compare rays with the sheet their camera
      // filmed.
      auto history = std::make_shared<std::deque<std::pair<double, sim::SheetMesh>>>();
      if (hold_errors && queue[i].source != "oracle")
        options.observe = [&, history,
                           seed = queue[i].seed](const trials::TrialOptions::Moment& m) {
          if (hold_markers) {
            history->emplace_back(m.world.time_s(), m.world.sheet_mesh());
            if (history->size() > 12) history->pop_front();
          }
          const std::string path = robot::path_string(m.controller.state());
          if (!m.model || path.find("attempt/hold") == std::string::npos) return;
          if (m.world.time_s() < next_report_s) return;
          next_report_s = m.world.time_s() + 0.5;
          const evaluation::ModelError e =
              evaluation::model_error(*m.model, m.world.sheet_mesh(), layout);
          const std::lock_guard lock(print);
          std::fprintf(stderr,
                       "%s seed %u, %.1f s: model %.1f mm RMS (max %.1f); marker centres: %d "
                       "seen %.1f mm RMS, %d hidden %.1f mm; %d markers in the cameras\n",
                       queue[i].source.c_str(), seed, m.world.time_s(), e.surface_rms_mm,
                       e.surface_max_mm, e.seen_markers, e.seen_center_rms_mm, e.hidden_markers,
                       e.hidden_center_rms_mm, m.markers_seen);
          if (hold_markers && m.tracker != nullptr)
            print_marker_errors(
                *m.tracker, *m.model, m.world.sheet_mesh(),
                [&](std::size_t c) -> const sim::SheetMesh& {
                  // Camera c films at (k + c / n) periods (trials::run_pickup_trial), before the
                  // step that precedes this moment.
                  const double period_s = 1.0 / options.camera_rate_hz;
                  const double n = static_cast<double>(rig.size());
                  const double k = std::floor((m.world.time_s() - options.step_s) / period_s -
                                              static_cast<double>(c) / n + 1e-9);
                  const double filmed_s = (k + static_cast<double>(c) / n) * period_s;
                  for (const auto& [t, mesh] : *history)
                    if (t >= filmed_s - 1e-9) return mesh;
                  return history->back().second;
                },
                layout);
        };
      rows[i] = row_of(trials::run_pickup_trial(options, rig, layout), queue[i].source);
      const std::lock_guard lock(print);
      std::fprintf(stderr, "[%zu/%zu] %s seed %u: %s (%.1f s world, %.1f s CPU)%s%s\n", i + 1,
                   queue.size(), rows[i].source.c_str(), rows[i].seed,
                   rows[i].success ? "success" : "failed", rows[i].world_s, rows[i].cost_s,
                   rows[i].success ? "" : ": ", rows[i].cause.c_str());
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::max(1, jobs); ++j)
    threads.emplace_back(worker);
  for (auto& t : threads)
    t.join();
  return rows;
}

/// One trial through the services: `papertrack demo --task pickup`, its --result file read.
Row run_over_dds(const fs::path& papertrack, const std::string& model, std::uint32_t seed,
                 int domain, const fs::path& out_dir, const std::optional<std::string>& rig_folder,
                 const geometry::CameraRig& rig, const markers::SheetLayout& layout) {
  const fs::path dir = out_dir / ("dds_" + model + "_" + std::to_string(seed));
  fs::create_directories(dir);
  const fs::path result_file = dir / "result.json";
  fs::remove(result_file);
  process::SpawnOptions spawn;
  spawn.argv = {papertrack.string(),
                "demo",
                "--task",
                "pickup",
                "--seed",
                std::to_string(seed),
                "--model",
                model,
                "--domain",
                std::to_string(domain),
                "--out",
                dir.string(),
                "--result",
                result_file.string(),
                "--quiet"};
  if (rig_folder) spawn.argv.insert(spawn.argv.end(), {"--rig", *rig_folder});
  spawn.stdout_path = dir / "demo.log";
  spawn.stderr_path = dir / "demo.log";
  const auto start = std::chrono::steady_clock::now();
  process::ChildProcess child = process::ChildProcess::spawn(spawn);
  // The demo bounds its own run; this only guards against a demo that does not.
  if (!child.wait_for(std::chrono::minutes(10))) child.stop();
  Row row;
  row.source = model;
  row.dds = true;
  row.seed = seed;
  row.cost_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::ifstream in(result_file);
  if (!in) {
    row.cause = "the demo wrote no result (exit " +
                std::to_string(child.exit_status().value_or(-1)) + "; " + dir.string() +
                "/demo.log)";
    return row;
  }
  // The sheet's start, drawn from the seed as papertrack-sim run --robot --seed draws it.
  const robot_sim::SheetStart drawn =
      robot_sim::random_sheet_start(seed, layout.spec().width_mm, layout.spec().height_mm,
                                    robot_sim::reachable_start_area({}, rig.workspace()));
  const robot_sim::StartPose pose =
      robot_sim::start_pose(drawn, layout.spec().width_mm, layout.spec().height_mm);
  row.x_m = pose.x_m;
  row.y_m = pose.y_m;
  row.yaw_deg = pose.yaw_rad * 180.0 / std::numbers::pi;
  row.curled = drawn.bend.has_value();
  // A key the demo leaves null (no success, no time) reads as the fallback.
  const auto number = [](const nlohmann::json& r, const char* key, double fallback) {
    return r.contains(key) && r[key].is_number() ? r[key].get<double>() : fallback;
  };
  try {
    const nlohmann::json r = nlohmann::json::parse(in);
    row.success = r.value("success", false);
    row.truth_success = r.value("truth_success", false);
    row.time_to_success_s = number(r, "time_to_success_s", 0.0);
    row.cause = r.value("cause", std::string());
    row.final_state = r.value("final_state", std::string());
    row.retries = r.value("retries", 0u);
    row.best_hold_s = number(r, "best_hold_s", 0.0);
    row.worst_model_rms_mm = number(r, "worst_model_rms_mm", 0.0);
  } catch (const nlohmann::json::exception& e) {
    row.cause = std::string("unreadable result: ") + e.what();
  }
  return row;
}

nlohmann::json to_json(const Row& r) {
  return {{"source", r.source},
          {"dds", r.dds},
          {"seed", r.seed},
          {"x_m", r.x_m},
          {"y_m", r.y_m},
          {"yaw_deg", r.yaw_deg},
          {"curled", r.curled},
          {"success", r.success},
          {"truth_success", r.truth_success},
          {"time_to_success_s", r.time_to_success_s},
          {"cause", r.cause},
          {"final_state", r.final_state},
          {"retries", r.retries},
          {"best_hold_s", r.best_hold_s},
          {"worst_model_rms_mm", r.worst_model_rms_mm},
          {"cost_s", r.cost_s},
          {"world_s", r.world_s}};
}

Row row_from_json(const nlohmann::json& j) {
  Row r;
  r.source = j.at("source").get<std::string>();
  r.dds = j.at("dds").get<bool>();
  r.seed = j.at("seed").get<std::uint32_t>();
  r.x_m = j.at("x_m").get<double>();
  r.y_m = j.at("y_m").get<double>();
  r.yaw_deg = j.at("yaw_deg").get<double>();
  r.curled = j.at("curled").get<bool>();
  r.success = j.at("success").get<bool>();
  r.truth_success = j.at("truth_success").get<bool>();
  r.time_to_success_s = j.at("time_to_success_s").get<double>();
  r.cause = j.at("cause").get<std::string>();
  r.final_state = j.at("final_state").get<std::string>();
  r.retries = j.at("retries").get<std::uint32_t>();
  r.best_hold_s = j.at("best_hold_s").get<double>();
  r.worst_model_rms_mm = j.at("worst_model_rms_mm").get<double>();
  r.cost_s = j.at("cost_s").get<double>();
  r.world_s = j.at("world_s").get<double>();
  return r;
}

/// Failure causes with their numbers blanked, so that alike failures count together.
std::string cause_kind(const std::string& cause) {
  static const std::regex number(R"(-?[0-9]+(\.[0-9]+)?)");
  return std::regex_replace(cause, number, "#");
}

struct Summary {
  int trials = 0, successes = 0, truth_successes = 0;
  std::vector<double> times_s, costs_s;
};

std::map<std::string, Summary> summarise(const std::vector<Row>& rows) {
  std::map<std::string, Summary> out;
  for (const Row& r : rows) {
    Summary& s = out[r.source + (r.dds ? " (DDS)" : "")];
    ++s.trials;
    s.costs_s.push_back(r.cost_s);
    if (r.truth_success) ++s.truth_successes;
    if (r.success) {
      ++s.successes;
      s.times_s.push_back(r.time_to_success_s);
    }
  }
  return out;
}

void write_plot(const std::string& path, const std::vector<Row>& rows) {
  const auto summary = summarise(rows);
  const int w = 900, h = 480, left = 60, top = 75, bottom = 90, mid = 430;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto text = [&](const std::string& s, cv::Point p, double scale = 0.45,
                        cv::Scalar c = {0, 0, 0}) {
    cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
  };
  text("success (filled), picked up by truth (outline)", {left, 25}, 0.45);
  text("time to success (world s), each trial", {mid + 40, 25}, 0.55);
  const int plot_h = h - top - bottom;
  const auto py = [&](double f) { return top + static_cast<int>(plot_h * (1.0 - f)); };
  for (int k = 0; k <= 4; ++k) {
    cv::line(img, {left, py(k / 4.0)}, {mid - 10, py(k / 4.0)}, {225, 225, 225});
    text(std::to_string(25 * k) + "%", {10, py(k / 4.0) + 5});
  }
  cv::line(img, {left, py(0.9)}, {mid - 10, py(0.9)}, {60, 60, 220}, 1, cv::LINE_AA);
  text("target 90%", {mid - 95, py(0.9) - 5}, 0.4, {60, 60, 220});
  const int n = static_cast<int>(summary.size());
  const int slot = n > 0 ? (mid - 10 - left) / n : 1;
  const cv::Scalar colours[] = {
      {40, 160, 40}, {200, 80, 20}, {120, 120, 120}, {40, 120, 220}, {160, 40, 160}};
  double max_t = 1.0;
  for (const Row& r : rows)
    if (r.success) max_t = std::max(max_t, r.time_to_success_s);
  max_t = std::ceil(max_t / 10.0) * 10.0;
  const int tx0 = mid + 40, tx1 = w - 20;
  for (int k = 0; k <= 4; ++k) {
    const int x = tx0 + (tx1 - tx0) * k / 4;
    cv::line(img, {x, top}, {x, top + plot_h}, {225, 225, 225});
    char label[16];
    std::snprintf(label, sizeof label, "%.0f", max_t * k / 4);
    text(label, {x - 8, top + plot_h + 18});
  }
  int i = 0;
  for (const auto& [name, s] : summary) {
    const cv::Scalar colour = colours[i % 5];
    const double rate = s.trials ? static_cast<double>(s.successes) / s.trials : 0.0;
    const int x = left + i * slot + slot / 6;
    // Filled: the judge's success; outlined: picked up, judged on the true sheet alone.
    const double truth_rate = s.trials ? static_cast<double>(s.truth_successes) / s.trials : 0.0;
    cv::rectangle(img, {x, py(truth_rate)}, {x + slot * 2 / 3, py(0)}, colour, 2);
    cv::rectangle(img, {x, py(rate)}, {x + slot * 2 / 3, py(0)}, colour, cv::FILLED);
    char label[64];
    std::snprintf(label, sizeof label, "%d/%d", s.successes, s.trials);
    text(label, {x, py(std::max(rate, truth_rate)) - 6});
    if (s.truth_successes != s.successes) {
      std::snprintf(label, sizeof label, "(%d)", s.truth_successes);
      text(label, {x, py(std::max(rate, truth_rate)) - 22}, 0.4, colour);
    }
    text(name, {x - 4, h - bottom + 22 + 16 * (i % 2)}, 0.4);
    const int row_y = top + 10 + (plot_h - 20) * i / std::max(1, n - 1);
    text(name, {tx0, row_y - 6}, 0.35, colour);
    for (double t : s.times_s)
      cv::circle(img, {tx0 + static_cast<int>((tx1 - tx0) * t / max_t), row_y + 4}, 4, colour,
                 cv::FILLED, cv::LINE_AA);
    ++i;
  }
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write " + path);
}

std::string markdown(const std::vector<Row>& rows, const std::string& command) {
  std::ostringstream md;
  char line[1024];
  md << "<!-- written by bench/pickup_eval (the command is under Results); edit the program, not "
        "this file -->\n";
  md << R"md(## How it is measured

Seeded trials of the whole closed loop of the paper's section VI: the right hand bulges the sheet,
the left hand pinches the ridge, the right lets go, the left lifts and holds (docs/task.md).

**The trials.** Each seed draws a start (`robot_sim::random_sheet_start`): the sheet front up,
flat or (30 %) with its last 30-60 mm curled, its yaw uniform, its centre anywhere in the cameras'
workspace within the hands' reach with all four corners inside. The same seeds are used for every
source, so rows compare the same starts.

- **In one process** (`trials::run_pickup_trial`, common/trials): the simulated robot and its
  sheet (docs/robot_sim.md), the five cameras of the rig (`--rig`, else the default rig) rendered
  with their usual effects at 15 Hz, the detector, the tracker (`--model`) and `task::PickupController`, stepped on the world's
  clock faster than real time; Paper3D reaches the controller 60 ms after capture and RobotState
  at 30 Hz, as the services do.
- **Over DDS** (`papertrack demo --task pickup --seed S --model M`): the same libraries as real
  processes (world, five captures, modeller, task controller) on loopback DDS, one run per trial
  (docs/services/papertrack.md).
- **Oracle**: the controller fed the true sheet (`evaluation::true_paper_state`) instead of the
  tracked one, so that control failures and tracking failures can be told apart.

**Success** (`evaluation::PickupJudge`, from the ground truth, never the controller's word): for
2 s without a break the true sheet's lowest point is at least 10 cm above the table, the left
hand holds it and no right fingertip touches it, and the tracked model is within 5 mm RMS of the
true sheet. "Picked up (truth only)" is the same judge without the model's condition.

)md";
  md << "## Results\n\n";
  md << "Command: `" << command << "`\n\n";
  md << "| source | trials | successes | rate | picked up (truth only) | time to success median / "
        "p90 (world s) | cost per trial (median) |\n|---|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& [name, s] : summarise(rows)) {
    const bool dds = name.find("DDS") != std::string::npos;
    std::string times = "-";
    if (!s.times_s.empty())
      times = std::to_string(static_cast<int>(std::lround(stats::median(s.times_s)))) + " / " +
              std::to_string(static_cast<int>(std::lround(stats::percentile(s.times_s, 0.9))));
    const auto percent = [&](int n) { return s.trials ? 100.0 * n / s.trials : 0.0; };
    std::snprintf(line, sizeof line, "| %s | %d | %d | %.0f %% | %d (%.0f %%) | %s | %.1f s %s |\n",
                  name.c_str(), s.trials, s.successes, percent(s.successes), s.truth_successes,
                  percent(s.truth_successes), times.c_str(),
                  s.costs_s.empty() ? 0.0 : stats::median(s.costs_s), dds ? "wall" : "CPU");
    md << line;
  }
  md << "\n### Failures by cause\n\n| source | cause (numbers as #) | trials |\n|---|---|---:|\n";
  std::map<std::pair<std::string, std::string>, int> causes;
  for (const Row& r : rows)
    if (!r.success) ++causes[{r.source + (r.dds ? " (DDS)" : ""), cause_kind(r.cause)}];
  if (causes.empty()) md << "| - | none | 0 |\n";
  for (const auto& [key, count] : causes)
    md << "| " << key.first << " | " << key.second << " | " << count << " |\n";
  md << "\n### Every trial\n\n| source | seed | start x, y (m), yaw (deg) | curled | result | "
        "picked up (truth) | time (s) | retries | best hold (s) | worst model RMS in hold (mm) | "
        "final state / cause |\n|---|---:|---|---|---|---|---:|---:|---:|---:|---|\n";
  for (const Row& r : rows) {
    std::snprintf(
        line, sizeof line,
        "| %s%s | %u | %.2f, %.2f, %.0f | %s | %s | %s | %s | %u | %.1f | %.1f | %s |\n",
        r.source.c_str(), r.dds ? " (DDS)" : "", r.seed, r.x_m, r.y_m, r.yaw_deg,
        r.curled ? "yes" : "", r.success ? "success" : "**failed**", r.truth_success ? "yes" : "no",
        r.success ? std::to_string(r.time_to_success_s).substr(0, 4).c_str() : "-", r.retries,
        r.best_hold_s, r.worst_model_rms_mm, r.success ? r.final_state.c_str() : r.cause.c_str());
    md << line;
  }
  return md.str();
}

/// Writes the report into `file`: when the file already has the results markers, only the part
/// between them is replaced, so that the analysis written around them stays.
void write_report(const std::string& file, const std::string& md) {
  const std::string begin = "<!-- pickup_eval results -->\n",
                    end = "<!-- /pickup_eval results -->\n";
  std::string text = begin + md + end;
  if (std::ifstream in(file); in) {
    const std::string old((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto b = old.find(begin), e = old.find(end);
    if (b != std::string::npos && e != std::string::npos && b < e)
      text = old.substr(0, b) + text + old.substr(e + end.size());
  }
  std::ofstream out(file);
  if (!(out << text)) throw std::runtime_error("cannot write " + file);
}

int run(const cli::Args& args, const std::string& command) {
  if (args.help()) {
    std::cout << kUsage;
    return 0;
  }
  if (!args.positional().empty())
    throw cli::UsageError("unexpected argument '" + args.positional().front() + "'");
  const int trials = args.integer("--trials", 50, 0, 10000);
  const int oracle_trials = args.integer("--oracle-trials", trials, 0, 10000);
  const int dds_trials = args.integer("--dds-trials", 0, 0, 1000);
  const auto first_seed = static_cast<std::uint32_t>(args.integer("--first-seed", 1, 0, 1 << 30));
  const int jobs = args.integer("--jobs", 2, 1, 64);
  const double max_world_s = args.number("--max-world-s", 120.0, 1.0, 3600.0);
  const auto sources =
      cli::split_list(args.value("--sources").value_or("physics,isometric,oracle"));
  for (const auto& s : sources)
    if (s != "oracle" && !models::model_kind_from_name(s))
      throw cli::UsageError("unknown source '" + s + "' (a model name or oracle)");
  const auto dds_models = cli::split_list(args.value("--dds-models").value_or("physics,isometric"));
  for (const auto& m : dds_models)
    if (!models::model_kind_from_name(m)) throw cli::UsageError("unknown model '" + m + "'");
  const fs::path out_dir = args.value("--out").value_or("out/pickup_eval");

  const markers::SheetLayout layout = markers::SheetLayout::make({});
  const std::optional<std::string> rig_folder = args.value("--rig");
  const geometry::CameraRig rig = geometry::load_rig_or_default(rig_folder);
  std::vector<Row> rows = run_in_process(sources, trials, oracle_trials, first_seed, jobs,
                                         max_world_s, !args.has("--instant-cameras"),
                                         args.has("--hold-errors") || args.has("--hold-markers"),
                                         args.has("--hold-markers"), rig, layout);

  if (dds_trials > 0) {
    std::optional<fs::path> program;
    if (const auto given = args.value("--papertrack"))
      program = *given;
    else
      program = process::find_program("papertrack");
    if (!program) {
      std::error_code ec;
      const fs::path beside = fs::read_symlink("/proc/self/exe", ec).parent_path().parent_path() /
                              "services" / "papertrack" / "papertrack";
      if (!ec && fs::exists(beside)) program = beside;
    }
    if (!program) throw std::runtime_error("papertrack not found: give --papertrack PROGRAM");
    const int domain = args.integer("--dds-domain", 160, 0, 232);
    for (const auto& model : dds_models) {
      for (int k = 0; k < dds_trials; ++k) {
        const auto seed = first_seed + static_cast<std::uint32_t>(k);
        rows.push_back(
            run_over_dds(*program, model, seed, domain, out_dir, rig_folder, rig, layout));
        const Row& r = rows.back();
        std::fprintf(stderr, "DDS %s seed %u: %s (%.0f s wall)%s%s\n", model.c_str(), seed,
                     r.success ? "success" : "failed", r.cost_s, r.success ? "" : ": ",
                     r.cause.c_str());
      }
    }
  }

  // Rows of earlier runs (--load-rows A.json,B.json): one report over runs made apart, such as
  // the in-process trials and the DDS trials run side by side.
  for (const auto& file : cli::split_list(args.value("--load-rows").value_or(""))) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot read " + file);
    try {
      for (const auto& j : nlohmann::json::parse(in))
        rows.push_back(row_from_json(j));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(file + ": not rows of pickup_eval (" + e.what() + ")");
    }
  }
  if (const auto file = args.value("--save-rows")) {
    nlohmann::json all = nlohmann::json::array();
    for (const Row& r : rows)
      all.push_back(to_json(r));
    std::ofstream out(*file);
    if (!(out << all.dump(1) << "\n")) throw std::runtime_error("cannot write " + *file);
  }
  const std::string md = markdown(rows, command);
  if (const auto file = args.value("--markdown")) {
    write_report(*file, md);
  } else {
    std::cout << md;
  }
  if (const auto plot = args.value("--plot")) write_plot(*plot, rows);
  return 0;
}

}  // namespace
}  // namespace papertrack

int main(int argc, char** argv) {
  std::string command = "pickup_eval";
  for (int i = 1; i < argc; ++i)
    command += std::string(" ") + argv[i];
  return papertrack::cli::run_main("pickup_eval", [&] {
    const papertrack::cli::Args args(
        argc, argv,
        {"--trials", "--oracle-trials", "--sources", "--first-seed", "--jobs", "--dds-trials",
         "--dds-models", "--papertrack", "--dds-domain", "--max-world-s", "--markdown", "--plot",
         "--out", "--save-rows", "--load-rows", "--rig"},
        {"--instant-cameras", "--hold-errors", "--hold-markers"});
    return papertrack::run(args, command);
  });
}
