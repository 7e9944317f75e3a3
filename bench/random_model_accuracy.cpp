// The paper models on random still sheets they were never tuned on (docs/accuracy.md, "Random
// scenes"): sim::random_scene bends (troughs, arches, curls, S-bends, folds, folded corners,
// either face up, anywhere on the table), each measured twice: uncovered, and with hands resting
// on it that hide a random 5-25 % of the markers (sim::plan_hands_to_hide). Through the real
// pipeline: the five default-rig cameras rendered (sim::MeshRenderer, typical camera effects),
// the detector, tracking::PaperTracker as papertrack-reconstruct runs it (one delivery per
// camera), from a cold start. "first" is the state after the first frame set; "settled" after
// the same frame set fed `--frames` times (a still sheet filmed for that many frames).
//
//   build/bench/random_model_accuracy [--scenes N] [--first-seed S] [--models m,n] [--frames F]
//                                     [--jobs J] [--markdown FILE] [--csv FILE] [--nodes-csv FILE]
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "papertrack/cli/args.hpp"
#include "papertrack/estimation/from_detections.hpp"
#include "papertrack/evaluation/model_error.hpp"
#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/node_confidence.hpp"
#include "papertrack/sim/hands.hpp"
#include "papertrack/sim/hiding.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/random_scene.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "papertrack/stats/percentile.hpp"
#include "papertrack/tracking/tracker.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"

namespace {

using namespace papertrack;

constexpr const char* kUsage =
    "Usage: random_model_accuracy [--scenes N] [--first-seed S] [--models m,n] [--frames F]\n"
    "                             [--jobs J] [--markdown FILE] [--csv FILE]\n"
    "The paper models on N random still sheets (sim::random_scene), uncovered and with hands\n"
    "hiding 5-25 % of the markers, through rendering, detection and tracking from a cold start:\n"
    "distributions of the first frame's and the settled model's errors against the truth.\n"
    "  --scenes N      random scenes (default 200), seeds S .. S+N-1 (--first-seed, default 1)\n"
    "  --frames F      times the frame set is fed (default 10): 'settled' is after the last\n"
    "  --jobs J        scenes measured in parallel (default 1)\n"
    "  --csv FILE      one line per scene, condition and model\n"
    "  --nodes-csv FILE  one line per node: support, uncertainty and true error\n";

constexpr double kCameraRateHz = 15.0;

enum Condition { kVisible = 0, kHands = 1 };
constexpr const char* kConditionNames[] = {"all visible", "hands hiding 5-25 %"};

// One marker's centre error and how many cameras detected it.
struct MarkerSample {
  int cameras = 0;
  double first_mm = 0.0;
  double settled_mm = 0.0;
};

// One node's confidence against its true error.
struct NodeSample {
  models::NodeSupport support = models::NodeSupport::kExtrapolated;
  float distance_mm = 0.0f;
  float uncertainty_mm = 0.0f;
  float error_mm = 0.0f;
};

struct Run {  // one scene, condition and model
  std::string description;
  double hidden_fraction = 0.0;
  evaluation::ModelError first, settled;
  std::vector<MarkerSample> markers;
  double settled_update_ms = 0.0;
  std::vector<NodeSample> first_nodes, settled_nodes;
};

std::vector<NodeSample> node_samples(const models::PaperState& state, const sim::SheetMesh& truth,
                                     const markers::SheetLayout& layout) {
  const auto confidence = models::node_confidence(state, layout);
  const auto errors = evaluation::node_errors_mm(state, truth);
  std::vector<NodeSample> out;
  for (std::size_t i = 0; i < errors.size(); ++i)
    out.push_back({confidence[i].support, static_cast<float>(confidence[i].data_distance_mm),
                   static_cast<float>(confidence[i].uncertainty_mm),
                   static_cast<float>(errors[i])});
  return out;
}

struct SceneRuns {
  // [condition][model]
  std::vector<std::vector<Run>> runs{2};
};

// Per marker: its centre's error (mm) in a state against the truth.
std::vector<double> centre_errors_mm(const models::PaperState& state, const sim::SheetMesh& truth,
                                     const markers::SheetLayout& layout) {
  std::vector<double> errors;
  for (const auto& m : state.markers) {
    const auto* placed = layout.find(m.id);
    const Eigen::Vector3d t = truth.point_m(placed->center_mm.x, placed->center_mm.y);
    errors.push_back((m.world_T_marker.translation() - t).norm() * 1e3);
  }
  return errors;
}

struct Bench {
  markers::SheetLayout layout = markers::SheetLayout::make({});
  geometry::CameraRig rig = geometry::make_default_rig(kCameraRateHz);
  std::vector<models::ModelKind> kinds;
  int frames = 10;

  SceneRuns measure(std::uint32_t seed, sim::MeshRenderer& renderer,
                    std::vector<vision::MarkerDetector>& detectors) const {
    const auto& cameras = rig.cameras();
    const sim::RandomScene scene = sim::random_scene(seed);
    SceneRuns out;
    for (const Condition condition : {kVisible, kHands}) {
      sim::WorldState world;
      world.sheet = scene.sheet;
      double hidden_fraction = 0.0;
      if (condition == kHands) {
        std::mt19937 rng(seed * 2654435761u + 17u);
        const double target = 0.05 + 0.20 * (static_cast<double>(rng()) / 4294967296.0);
        const auto plan = sim::plan_hands_to_hide(world, layout, cameras, target, seed);
        hidden_fraction = plan.hidden_fraction;
        for (const auto& hand : plan.hands)
          world.hands.push_back(sim::hand_on_sheet(hand, world.sheet));
      }
      std::vector<std::vector<estimation::MarkerPixels>> pixels(cameras.size());
      std::map<int, int> cameras_of;  // marker id -> cameras that detected it
      for (std::size_t c = 0; c < cameras.size(); ++c) {
        const cv::Mat image =
            renderer.render(world, cameras[c], sim::typical_camera_effects(),
                            sim::synthetic_frame_seed(seed, cameras[c].id(), condition));
        const auto found = detectors[c].detect(vision::view_of(image));
        pixels[c] = estimation::pixels_from_detections(c, found);
        for (const auto& o : pixels[c])
          ++cameras_of[o.marker_id];
      }
      for (const auto kind : kinds) {
        tracking::TrackerOptions options;
        options.model = kind;
        options.max_data_age_s = 0.5 / kCameraRateHz;  // as papertrack-reconstruct
        tracking::PaperTracker tracker(cameras, layout, options);
        Run run;
        run.description = scene.description();
        run.hidden_fraction = hidden_fraction;
        std::vector<double> first_centres;
        for (int f = 0; f < frames; ++f) {
          for (std::size_t c = 0; c < cameras.size(); ++c)
            tracker.deliver(c, f / kCameraRateHz, pixels[c]);
          const auto& state = tracker.state();
          if (!state.initialised) break;
          if (f == 0) {
            run.first = evaluation::model_error(state, world.sheet, layout);
            first_centres = centre_errors_mm(state, world.sheet, layout);
            run.first_nodes = node_samples(state, world.sheet, layout);
          }
          if (f + 1 == frames) {
            run.settled = evaluation::model_error(state, world.sheet, layout);
            run.settled_update_ms = tracker.last_timing().model_s * 1e3;
            run.settled_nodes = node_samples(state, world.sheet, layout);
            const auto settled_centres = centre_errors_mm(state, world.sheet, layout);
            for (std::size_t m = 0; m < state.markers.size(); ++m) {
              const auto it = cameras_of.find(state.markers[m].id);
              run.markers.push_back(
                  {it == cameras_of.end() ? 0 : it->second, first_centres[m], settled_centres[m]});
            }
          }
        }
        out.runs[condition].push_back(std::move(run));
      }
    }
    return out;
  }
};

std::string distribution(std::vector<double> v) {
  char s[96];
  std::snprintf(s, sizeof s, "%.2f | %.2f | %.2f", stats::median(v), stats::percentile(v, 0.9),
                v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()));
  return s;
}

int run(const cli::Args& args) {
  if (args.help()) {
    std::cout << kUsage;
    return 0;
  }
  if (!args.positional().empty())
    throw cli::UsageError("unexpected argument '" + args.positional().front() + "'");
  Bench bench;
  const std::vector<std::string> model_names =
      cli::split_list(args.value("--models").value_or("softmax,physics,isometric"));
  bench.kinds = models::model_kinds_from_names(model_names);
  const int scenes = args.integer("--scenes", 200, 1, 100000);
  const auto first_seed = static_cast<std::uint32_t>(args.integer("--first-seed", 1, 0, 1 << 30));
  bench.frames = args.integer("--frames", 10, 1, 1000);
  const int jobs = args.integer("--jobs", 1, 1, 64);

  std::vector<SceneRuns> results(static_cast<std::size_t>(scenes));
  std::atomic<int> next{0};
  std::mutex log_mutex;
  const auto worker = [&] {
    sim::MeshRenderer renderer(bench.layout);
    std::vector<vision::MarkerDetector> detectors(bench.rig.size());
    for (int i = next++; i < scenes; i = next++) {
      results[static_cast<std::size_t>(i)] =
          bench.measure(first_seed + static_cast<std::uint32_t>(i), renderer, detectors);
      const std::lock_guard lock(log_mutex);
      std::fprintf(stderr, "%s\n",
                   results[static_cast<std::size_t>(i)].runs[0][0].description.c_str());
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j)
    threads.emplace_back(worker);
  worker();
  for (auto& t : threads)
    t.join();

  std::ostringstream md;
  char line[512];
  for (const Condition condition : {kVisible, kHands}) {
    std::vector<double> hidden;
    for (const auto& r : results)
      hidden.push_back(100 * r.runs[condition][0].hidden_fraction);
    std::snprintf(line, sizeof line,
                  "\n### %s (%d scenes; markers hidden: median %.0f %%, max %.0f %%)\n",
                  kConditionNames[condition], scenes, stats::median(hidden),
                  *std::max_element(hidden.begin(), hidden.end()));
    md << line;
    for (std::size_t m = 0; m < model_names.size(); ++m) {
      std::vector<double> rms_first, rms_settled, max_first, max_settled, seen_first, seen_settled;
      std::map<int, std::pair<std::vector<double>, std::vector<double>>> by_cameras;
      for (const auto& r : results) {
        const Run& run = r.runs[condition][m];
        rms_first.push_back(run.first.surface_rms_mm);
        rms_settled.push_back(run.settled.surface_rms_mm);
        max_first.push_back(run.first.surface_max_mm);
        max_settled.push_back(run.settled.surface_max_mm);
        seen_first.push_back(run.first.seen_center_rms_mm);
        seen_settled.push_back(run.settled.seen_center_rms_mm);
        for (const auto& s : run.markers) {
          auto& bucket = by_cameras[std::min(s.cameras, 3)];
          bucket.first.push_back(s.first_mm);
          bucket.second.push_back(s.settled_mm);
        }
      }
      md << "\n**" << model_names[m] << "**, " << kConditionNames[condition]
         << ": median | p90 | max over scenes (markers: over markers), mm\n\n";
      md << "| figure | first: median | p90 | max | settled: median | p90 | max |\n"
            "|---|---:|---:|---:|---:|---:|---:|\n";
      md << "| surface RMS | " << distribution(rms_first) << " | " << distribution(rms_settled)
         << " |\n";
      md << "| surface max | " << distribution(max_first) << " | " << distribution(max_settled)
         << " |\n";
      md << "| seen marker centres, RMS per scene | " << distribution(seen_first) << " | "
         << distribution(seen_settled) << " |\n";
      for (const auto& [cams, errors] : by_cameras) {
        const std::string label = cams == 0   ? "centres seen by no camera"
                                  : cams == 3 ? "centres seen by 3+ cameras"
                                              : "centres seen by " + std::to_string(cams) +
                                                    (cams == 1 ? " camera" : " cameras");
        md << "| " << label << " (" << errors.first.size() << ") | " << distribution(errors.first)
           << " | " << distribution(errors.second) << " |\n";
      }
    }
  }
  md << "\n### Node confidence (models::node_confidence) against the true error\n\n"
        "Share of nodes whose true error is within their uncertainty, by support (their share of "
        "all nodes); median uncertainty; scenes whose worst error outside the extrapolated nodes "
        "exceeds 10 mm.\n\n"
        "| condition | model | state | data: within (nodes) | interpolated | extrapolated | "
        "median uncertainty mm (data / interp. / extrap.) | scenes > 10 mm outside extrapolated |\n"
        "|---|---|---|---|---|---|---|---:|\n";
  for (const Condition condition : {kVisible, kHands}) {
    for (std::size_t m = 0; m < model_names.size(); ++m) {
      for (const bool settled : {false, true}) {
        long total = 0;
        long count[3] = {0, 0, 0}, within[3] = {0, 0, 0};
        std::vector<double> uncertainty[3];
        int bad_scenes = 0;
        for (const auto& r : results) {
          const Run& run = r.runs[condition][m];
          double worst_outside = 0.0;
          for (const NodeSample& n : settled ? run.settled_nodes : run.first_nodes) {
            const int k = static_cast<int>(n.support);
            ++count[k];
            ++total;
            within[k] += n.error_mm <= n.uncertainty_mm ? 1 : 0;
            uncertainty[k].push_back(n.uncertainty_mm);
            if (n.support != models::NodeSupport::kExtrapolated)
              worst_outside = std::max(worst_outside, static_cast<double>(n.error_mm));
          }
          bad_scenes += worst_outside > 10.0 ? 1 : 0;
        }
        const auto cell = [&](int k) {
          char c[64];
          std::snprintf(
              c, sizeof c, "%.1f %% (%.0f %%)",
              count[k] ? 100.0 * static_cast<double>(within[k]) / static_cast<double>(count[k])
                       : 0.0,
              total ? 100.0 * static_cast<double>(count[k]) / static_cast<double>(total) : 0.0);
          return std::string(c);
        };
        std::snprintf(
            line, sizeof line, "| %s | %s | %s | %s | %s | %s | %.1f / %.1f / %.1f | %d |\n",
            kConditionNames[condition], model_names[m].c_str(), settled ? "settled" : "first",
            cell(0).c_str(), cell(1).c_str(), cell(2).c_str(), stats::median(uncertainty[0]),
            stats::median(uncertainty[1]), stats::median(uncertainty[2]), bad_scenes);
        md << line;
      }
    }
  }
  if (const auto file = args.value("--nodes-csv")) {
    std::ofstream out(*file);
    out << "scene,condition,model,settled,support,distance_mm,uncertainty_mm,error_mm\n";
    for (int i = 0; i < scenes; ++i)
      for (const Condition condition : {kVisible, kHands})
        for (std::size_t m = 0; m < model_names.size(); ++m)
          for (const bool settled : {false, true}) {
            const Run& r = results[static_cast<std::size_t>(i)].runs[condition][m];
            for (const NodeSample& n : settled ? r.settled_nodes : r.first_nodes) {
              std::snprintf(line, sizeof line, "%d,%d,%s,%d,%d,%.1f,%.2f,%.3f\n", i, condition,
                            model_names[m].c_str(), settled ? 1 : 0, static_cast<int>(n.support),
                            static_cast<double>(n.distance_mm),
                            static_cast<double>(n.uncertainty_mm), static_cast<double>(n.error_mm));
              out << line;
            }
          }
    if (!out) throw std::runtime_error("cannot write " + *file);
  }
  if (const auto file = args.value("--markdown")) {
    std::ofstream out(*file);
    if (!(out << md.str())) throw std::runtime_error("cannot write " + *file);
  } else {
    std::cout << md.str();
  }
  if (const auto file = args.value("--csv")) {
    std::ofstream out(*file);
    out << "seed,condition,model,hidden_percent,first_rms_mm,first_max_mm,settled_rms_mm,"
           "settled_max_mm,settled_seen_centre_rms_mm,settled_update_ms,scene\n";
    for (int i = 0; i < scenes; ++i)
      for (const Condition condition : {kVisible, kHands})
        for (std::size_t m = 0; m < model_names.size(); ++m) {
          const Run& r = results[static_cast<std::size_t>(i)].runs[condition][m];
          std::snprintf(line, sizeof line, "%u,%s,%s,%.1f,%.3f,%.3f,%.3f,%.3f,%.3f,%.2f,\"%s\"\n",
                        first_seed + static_cast<std::uint32_t>(i),
                        condition == kVisible ? "visible" : "hands", model_names[m].c_str(),
                        100 * r.hidden_fraction, r.first.surface_rms_mm, r.first.surface_max_mm,
                        r.settled.surface_rms_mm, r.settled.surface_max_mm,
                        r.settled.seen_center_rms_mm, r.settled_update_ms, r.description.c_str());
          out << line;
        }
    if (!out) throw std::runtime_error("cannot write " + *file);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("random_model_accuracy", [&] {
    const cli::Args args(argc, argv,
                         {"--scenes", "--first-seed", "--models", "--frames", "--jobs",
                          "--markdown", "--csv", "--nodes-csv"});
    return run(args);
  });
}
