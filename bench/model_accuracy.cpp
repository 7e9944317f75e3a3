// The paper models against the simulator's ground truth (docs/accuracy.md, "Accuracy, measured"):
// every model over every world scenario with 0, 25, 50 and 75 % of the markers hidden by hands
// resting on the sheet (sim::plan_hands_to_hide: occluders, not deleted data), through the whole
// pipeline: five rendered default-rig cameras, the detector, the tracker.
//
//   build/bench/model_accuracy [--scenarios a,b] [--hidden 0,25,50,75] [--models m,n]
//                              [--rounds N] [--seed S] [--async] [--markdown FILE] [--plot FILE]
//                              [--tracker-rig DIR]
//
// Cameras are synchronised (all five film round k at t = k / 15 s, delivered one after another),
// and the models are scored after each round, from the third on, against the truth at t; with
// --async camera i films at (k + i/5) / 15 s, as free-running cameras would, and the models are
// scored after every delivery (a moving sheet then adds its motion over the fused cameras' age).
// The hiding hands arrive after the two warm-up rounds: a tracker sees the sheet before it is
// covered, as it does when hands reach for it; what a model makes of the hidden part is then its
// memory of the shape (from a cold start, no model can know it).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "papertrack/cli/args.hpp"
#include "papertrack/estimation/from_detections.hpp"
#include "papertrack/evaluation/model_error.hpp"
#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/hiding.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "papertrack/stats/percentile.hpp"
#include "papertrack/tracking/tracker.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"

namespace {

using namespace papertrack;

constexpr const char* kUsage =
    "Usage: model_accuracy [--scenarios a,b] [--hidden 0,25,50,75] [--models m,n] [--rounds N]\n"
    "                      [--seed S] [--async] [--markdown FILE] [--plot FILE]\n"
    "Every paper model over every scenario and occlusion level, through rendering, detection and\n"
    "tracking, against the ground truth; markdown tables on stdout (or FILE), an error plot PNG.\n"
    "  --rounds N   camera rounds per static scenario (default 8; timed ones: 15 Hz over their\n"
    "               duration, at least N)\n"
    "  --tracker-rig DIR  track with this rig folder (e.g. a calibrated one) instead of the\n"
    "               true default rig the images are rendered with\n";

constexpr double kCameraRateHz = 15.0;
constexpr int kWarmupRounds = 2;

struct Cell {
  evaluation::ErrorAccumulator error;
  std::vector<double> update_ms;
  double hidden_fraction = 0.0;
};

// Mean surface RMS per model and hidden level, drawn as lines: the error plot.
void write_plot(const std::string& path, const std::vector<std::string>& models,
                const std::vector<int>& hidden,
                const std::map<std::string, std::map<int, double>>& mean_rms) {
  const int w = 720, h = 440, left = 70, right = 170, top = 40, bottom = 60;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double top_mm = 1.0;
  for (const auto& [m, levels] : mean_rms)
    for (const auto& [level, v] : levels)
      top_mm = std::max(top_mm, v);
  top_mm = std::ceil(top_mm * 1.1);
  const auto px = [&](int level) { return left + (w - left - right) * level / 75; };
  const auto py = [&](double mm) {
    return top + static_cast<int>((h - top - bottom) * (1.0 - std::min(mm, top_mm) / top_mm));
  };
  cv::line(img, {left, py(0)}, {w - right, py(0)}, cv::Scalar(0, 0, 0));
  cv::line(img, {left, py(0)}, {left, py(top_mm)}, cv::Scalar(0, 0, 0));
  for (int k = 0; k <= 4; ++k) {
    const double mm = top_mm * k / 4;
    char label[32];
    std::snprintf(label, sizeof label, "%.1f", mm);
    cv::putText(img, label, {10, py(mm) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0});
    cv::line(img, {left, py(mm)}, {w - right, py(mm)}, cv::Scalar(220, 220, 220));
  }
  for (int level : hidden)
    cv::putText(img, std::to_string(level) + "%", {px(level) - 12, h - bottom + 22},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0});
  cv::putText(img, "surface error RMS (mm), mean over scenarios, vs markers hidden", {left, 25},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0});
  const cv::Scalar colours[] = {{40, 40, 200}, {40, 160, 40}, {200, 80, 20}};
  for (std::size_t i = 0; i < models.size(); ++i) {
    const auto& levels = mean_rms.at(models[i]);
    const cv::Scalar colour = colours[i % 3];
    cv::Point previous{-1, -1};
    for (int level : hidden) {
      if (!levels.count(level)) continue;
      const cv::Point p{px(level), py(levels.at(level))};
      cv::circle(img, p, 4, colour, cv::FILLED, cv::LINE_AA);
      if (previous.x >= 0) cv::line(img, previous, p, colour, 2, cv::LINE_AA);
      previous = p;
    }
    const int y = top + 20 + 24 * static_cast<int>(i);
    cv::line(img, {w - right + 15, y}, {w - right + 45, y}, colour, 2, cv::LINE_AA);
    cv::putText(img, models[i], {w - right + 52, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.5, colour);
  }
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write " + path);
}

int run(const cli::Args& args) {
  if (args.help()) {
    std::cout << kUsage;
    return 0;
  }
  if (!args.positional().empty())
    throw cli::UsageError("unexpected argument '" + args.positional().front() + "'");
  const auto scenarios = args.value("--scenarios") ? cli::split_list(*args.value("--scenarios"))
                                                   : sim::scenario_names();
  std::vector<int> hidden;
  for (const auto& h : cli::split_list(args.value("--hidden").value_or("0,25,50,75"))) {
    const int v = std::stoi(h);
    if (v < 0 || v > 75) throw cli::UsageError("--hidden levels must be in 0..75");
    hidden.push_back(v);
  }
  const std::vector<std::string> model_names =
      cli::split_list(args.value("--models").value_or("softmax,physics,isometric"));
  const std::vector<models::ModelKind> kinds = models::model_kinds_from_names(model_names);
  const int rounds_min = args.integer("--rounds", 8, kWarmupRounds + 1, 1000);
  const auto seed = static_cast<std::uint32_t>(args.integer("--seed", 1, 0, 1 << 30));
  const bool async = args.has("--async");

  const auto layout = markers::SheetLayout::make({});
  const geometry::CameraRig rig = geometry::make_default_rig(kCameraRateHz);
  const std::vector<geometry::PinholeCamera>& cameras = rig.cameras();
  const auto tracker_rig_dir = args.value("--tracker-rig");
  const geometry::CameraRig tracker_rig =
      tracker_rig_dir ? geometry::load_rig(*tracker_rig_dir) : rig;
  for (std::size_t c = 0; c < cameras.size(); ++c)
    if (tracker_rig.size() != rig.size() || tracker_rig[c].id() != cameras[c].id())
      throw std::runtime_error("--tracker-rig: not the default rig's cameras");
  sim::MeshRenderer renderer(layout);
  std::vector<vision::MarkerDetector> detectors(cameras.size());
  const sim::FrameEffects effects = sim::typical_camera_effects();

  // results[hidden][scenario][model]
  std::map<int, std::map<std::string, std::map<std::string, Cell>>> results;
  for (const int level : hidden) {
    for (const auto& name : scenarios) {
      const std::unique_ptr<sim::Scenario> uncovered = sim::make_scenario(name, seed);
      std::unique_ptr<sim::Scenario> scenario = sim::make_scenario(name, seed);
      double hidden_fraction = 0.0;
      if (level > 0) {
        const auto plan = sim::plan_hands_to_hide(*scenario, layout, cameras, level / 100.0, seed);
        hidden_fraction = plan.hidden_fraction;
        scenario = sim::with_hands_on_sheet(std::move(scenario), plan.hands);
      }
      std::vector<tracking::PaperTracker> trackers;
      for (const auto kind : kinds) {
        tracking::TrackerOptions options;
        options.model = kind;
        // One round of the five cameras spans 1/15 s: keep every camera of the round.
        options.max_data_age_s = 1.0 / kCameraRateHz;
        trackers.emplace_back(tracker_rig.cameras(), layout, options);
      }
      const int rounds = std::max(
          rounds_min, static_cast<int>(std::ceil(scenario->duration_s() * kCameraRateHz)) + 1);
      for (int k = 0; k < rounds; ++k) {
        for (std::size_t c = 0; c < cameras.size(); ++c) {
          const double phase =
              async ? static_cast<double>(c) / static_cast<double>(cameras.size()) : 0.0;
          const double t = (k + phase) / kCameraRateHz;
          const sim::WorldState world = (k < kWarmupRounds ? *uncovered : *scenario).at(t);
          const cv::Mat image = renderer.render(
              world, cameras[c], effects, sim::synthetic_frame_seed(seed, cameras[c].id(), k));
          const auto found = detectors[c].detect(vision::view_of(image));
          const auto pixels = estimation::pixels_from_detections(c, found);
          for (std::size_t m = 0; m < trackers.size(); ++m) {
            const auto& state = trackers[m].deliver(c, t, pixels);
            if (k < kWarmupRounds || !state.initialised) continue;
            if (!async && c + 1 != cameras.size()) continue;  // score complete rounds
            Cell& cell = results[level][name][model_names[m]];
            cell.error.add(evaluation::model_error(state, world.sheet, layout));
            cell.update_ms.push_back(trackers[m].last_timing().model_s * 1e3);
            cell.hidden_fraction = hidden_fraction;
          }
        }
      }
      std::fprintf(stderr, "%s, %d %% hidden: done\n", name.c_str(), level);
    }
  }

  std::ostringstream md;
  char line[512];
  std::map<std::string, std::map<int, double>> mean_rms;
  for (const int level : hidden) {
    md << "\n### " << level << " % of the markers hidden\n\n";
    md << "| scenario | hidden (measured) | model | surface RMS mm | surface max mm | centre RMS "
          "mm (seen / hidden) | normal RMS deg | edge RMS % | edge max % | update ms (median) |\n";
    md << "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|\n";
    std::map<std::string, std::pair<double, int>> sums;
    for (const auto& name : scenarios) {
      for (const auto& model : model_names) {
        const auto sit = results[level][name].find(model);
        if (sit == results[level][name].end()) {
          md << "| " << name << " | | " << model << " | no state | | | | | | |\n";
          continue;
        }
        const Cell& cell = sit->second;
        const auto s = cell.error.summary();
        std::snprintf(line, sizeof line,
                      "| %s | %.0f %% | %s | %.2f | %.2f | %.2f (%.2f / %.2f) | %.2f | %.2f | %.2f "
                      "| %.2f |\n",
                      name.c_str(), 100 * cell.hidden_fraction, model.c_str(), s.surface_rms_mm,
                      s.surface_max_mm, s.center_rms_mm, s.seen_center_rms_mm,
                      s.hidden_center_rms_mm, s.marker_normal_rms_deg, s.edge_rms_percent,
                      s.edge_max_percent, stats::median(cell.update_ms));
        md << line;
        sums[model].first += s.surface_rms_mm;
        sums[model].second += 1;
      }
    }
    for (const auto& [model, sum] : sums)
      mean_rms[model][level] = sum.first / std::max(sum.second, 1);
  }
  md << "\nMean surface RMS over the scenarios (mm):\n\n| model |";
  for (int level : hidden)
    md << " " << level << " % hidden |";
  md << "\n|---|";
  for (std::size_t i = 0; i < hidden.size(); ++i)
    md << "---:|";
  md << "\n";
  for (const auto& model : model_names) {
    md << "| " << model << " |";
    for (int level : hidden) {
      std::snprintf(line, sizeof line, " %.2f |", mean_rms[model][level]);
      md << line;
    }
    md << "\n";
  }
  if (const auto file = args.value("--markdown")) {
    std::ofstream out(*file);
    if (!(out << md.str())) throw std::runtime_error("cannot write " + *file);
  } else {
    std::cout << md.str();
  }
  if (const auto plot = args.value("--plot")) write_plot(*plot, model_names, hidden, mean_rms);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("model_accuracy", [&] {
    const cli::Args args(argc, argv,
                         {"--scenarios", "--hidden", "--models", "--rounds", "--seed", "--markdown",
                          "--plot", "--tracker-rig"});
    return run(args);
  });
}
