// The detector on the synthetic world (the figures of docs/accuracy.md): every scenario, every
// camera of the default rig, rendered by sim::MeshRenderer, scored against
// sim::compute_ground_truth.
//
//   build/bench/world_detection_accuracy [--seeds N] [--misses] [--exposure]   (markdown table)
//
// Expected markers are those the truth calls readable (fully visible, gaps >= 2 px, bend <= 30
// degrees: sim::GroundTruthOptions); the fully visible but unreadable ones found anyway are
// counted on the side.
//
// --misses lists every expected marker the detector did not report, with what the truth says
// about it (height, view angles, bend) and the check that turned it down (the detector run again
// on a crop around it, whose DetectionStats then describe that one marker).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "papertrack/cli/args.hpp"
#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/ground_truth.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "papertrack/vision/image_io.hpp"
#include "papertrack/vision/local_threshold.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"

namespace {

using namespace papertrack;

constexpr const char* kUsage =
    "Usage: world_detection_accuracy [--seeds N] [--misses] [--exposure]\n"
    "The detector on every scenario (timed ones at start, middle, end) and every camera of the\n"
    "default rig; a markdown table per scenario on stdout (docs/accuracy.md).\n"
    "  --seeds N   seeds 1..N of each scenario (default 2)\n"
    "  --misses    also list each missed marker: truth height, view angles, bend, and the\n"
    "              detector check that rejected it\n"
    "  --exposure  render each frame as the camera's exposure centred on its time, with its\n"
    "              depth of field (the default optics: 10 ms, f/2, focused on the table)\n";

constexpr double kPi = 3.14159265358979323846;

struct Score {
  int views = 0, fully_visible = 0, expected = 0, found = 0, wrong = 0, dots = 0;
  int found_unreadable = 0;  // fully visible, not readable, found all the same
  double sq = 0, max = 0;
};

// Which check of the detector turns down the marker whose corners are given: the detector is run
// on a crop around it, with the frame's own threshold window.
std::string rejection(const cv::Mat& image, const std::vector<Eigen::Vector2d>& corners) {
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (const auto& c : corners) {
    x0 = std::min(x0, c.x()), y0 = std::min(y0, c.y());
    x1 = std::max(x1, c.x()), y1 = std::max(y1, c.y());
  }
  const double pad = 0.25 * std::max(x1 - x0, y1 - y0) + 6;
  const cv::Rect box =
      cv::Rect(cv::Point(int(x0 - pad), int(y0 - pad)), cv::Point(int(x1 + pad), int(y1 + pad))) &
      cv::Rect(0, 0, image.cols, image.rows);
  if (box.width < vision::kMinImageSidePx || box.height < vision::kMinImageSidePx) return "tiny";
  vision::DetectorOptions options;
  options.threshold.radius_px = vision::auto_threshold_radius(image.cols, image.rows);
  vision::MarkerDetector detector(options);
  const cv::Mat crop = image(box).clone();
  detector.detect(vision::view_of(crop));
  const vision::DetectionStats& s = detector.last_stats();
  if (s.candidates == 0) return "no candidate (topology)";
  std::string out;
  auto add = [&](int n, const char* what) {
    if (n == 0) return;
    if (!out.empty()) out.push_back(',');
    out.append(what).append("=").append(std::to_string(n));
  };
  add(s.accepted, "accepted-in-crop");
  add(s.too_small, "too_small");
  add(s.bar_order, "bar_order");
  add(s.bar_spacing, "bar_spacing");
  add(s.bar_shape, "bar_shape");
  add(s.marker_size, "marker_size");
  add(s.low_contrast, "low_contrast");
  add(s.dot_place, "dot_place");
  return out;
}

void print_row(const std::string& name, const Score& s) {
  std::printf("| %s | %d | %d | %d | %d (%.1f %%) | %d | %.3f px | %.3f px | %d of %d |\n",
              name.c_str(), s.views, s.fully_visible, s.expected, s.found,
              s.expected ? 100.0 * s.found / s.expected : 0.0, s.wrong,
              s.dots ? std::sqrt(s.sq / s.dots) : 0.0, s.max, s.found_unreadable,
              s.fully_visible - s.expected);
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("world_detection_accuracy", [&] {
    const cli::Args args(argc, argv, {"--seeds"}, {"--misses", "--exposure"});
    if (args.help()) {
      std::cout << kUsage;
      return 0;
    }
    if (!args.positional().empty())
      throw cli::UsageError("unexpected argument '" + args.positional().front() + "'");
    const int seeds = args.integer("--seeds", 2, 1, 100);
    const bool misses = args.has("--misses");
    const bool exposure = args.has("--exposure");
    const auto layout = markers::SheetLayout::make({});
    const geometry::CameraRig rig = geometry::make_default_rig();
    sim::MeshRenderer renderer(layout);
    vision::MarkerDetector detector;
    sim::FrameEffects effects;
    effects.blur_sigma_px = 0.6;
    effects.noise_sigma_grey = 2.0;
    std::vector<std::string> missed;
    std::printf(
        "| scenario | camera views | fully visible | readable | found (of readable) | wrong ids | "
        "dot error RMS | dot error max | unreadable found |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    Score all;
    for (const std::string& name : sim::scenario_names()) {
      Score s;
      for (int seed = 1; seed <= seeds; ++seed) {
        const auto scenario = sim::make_scenario(name, static_cast<std::uint32_t>(seed));
        const double d = scenario->duration_s();
        for (const double t :
             d > 0 ? std::vector<double>{0.0, 0.5 * d, d} : std::vector<double>{0.0}) {
          const sim::WorldState world = scenario->at(t);
          const sim::WorldFeed feed = [&](double at) -> std::optional<sim::WorldState> {
            return scenario->at(at);
          };
          const sim::FrameTruth truth = sim::compute_ground_truth(world, layout, rig.cameras());
          for (std::size_t c = 0; c < rig.size(); ++c) {
            const auto frame_seed = static_cast<std::uint32_t>(seed * 100 + c);
            cv::Mat image;
            if (exposure) {
              const sim::Exposure e = sim::plan_exposure(&feed, t, world, rig[c], effects);
              image = renderer.render_exposure(e.sub_frames, rig[c], e.effects, frame_seed);
            } else {
              image = renderer.render(world, rig[c], effects, frame_seed);
            }
            const auto found = detector.detect(vision::view_of(image));
            const sim::CameraTruth& cam = truth.cameras[c];
            ++s.views;
            std::map<int, std::size_t> index_of;  // marker id -> truth index
            std::vector<bool> was_found(truth.markers.size(), false);
            for (std::size_t k = 0; k < truth.markers.size(); ++k) {
              index_of[truth.markers[k].marker_id] = k;
              s.fully_visible += cam.markers[k].fully_visible;
              s.expected += cam.markers[k].readable;
            }
            for (const auto& m : found) {
              const auto it = index_of.find(m.id);
              if (it == index_of.end()) {
                ++s.wrong;
                continue;
              }
              const sim::MarkerTruth& mt = truth.markers[it->second];
              const Eigen::Vector2d centre = cam.points[mt.first_point].pixel_px;
              if (std::hypot(centre.x() - m.center_px.x, centre.y() - m.center_px.y) > 5.0) {
                ++s.wrong;  // an id read where that marker is not
                continue;
              }
              if (!cam.markers[it->second].readable) {
                s.found_unreadable += cam.markers[it->second].fully_visible;
                continue;
              }
              ++s.found;
              was_found[it->second] = true;
              for (const auto& dot : m.dots())
                for (std::size_t p = mt.first_point; p < mt.first_point + mt.point_count; ++p) {
                  const sim::TruthPoint& tp = truth.points[p];
                  if (tp.kind != sim::TruthPointKind::kDot || tp.bar != dot.bar ||
                      tp.index != dot.index)
                    continue;
                  const double e = std::hypot(cam.points[p].pixel_px.x() - dot.center_px.x,
                                              cam.points[p].pixel_px.y() - dot.center_px.y);
                  s.sq += e * e;
                  s.max = std::max(s.max, e);
                  ++s.dots;
                }
            }
            if (!misses) continue;
            for (std::size_t k = 0; k < truth.markers.size(); ++k) {
              if (!cam.markers[k].readable || was_found[k]) continue;
              const sim::MarkerTruth& mt = truth.markers[k];
              double max_angle = 0, min_angle = kPi, bend = 0;
              std::vector<Eigen::Vector2d> corners;
              const Eigen::Vector3d n0 = truth.points[mt.first_point].front_normal;
              for (std::size_t p = mt.first_point; p < mt.first_point + mt.point_count; ++p) {
                max_angle = std::max(max_angle, cam.points[p].view_angle_rad);
                min_angle = std::min(min_angle, cam.points[p].view_angle_rad);
                bend = std::max(
                    bend, std::acos(std::clamp(n0.dot(truth.points[p].front_normal), -1.0, 1.0)));
                if (truth.points[p].kind == sim::TruthPointKind::kCorner)
                  corners.push_back(cam.points[p].pixel_px);
              }
              char line[400];
              std::snprintf(line, sizeof line,
                            "%-11s seed %d t %.2f %s id %4d  height %5.1f px  gap %4.2f px  angle "
                            "%4.1f..%4.1f deg  bend %4.1f deg  %s",
                            name.c_str(), seed, t, cam.camera_id.c_str(), mt.marker_id,
                            cam.markers[k].height_px, cam.markers[k].min_gap_px,
                            min_angle * 180 / kPi, max_angle * 180 / kPi, bend * 180 / kPi,
                            rejection(image, corners).c_str());
              missed.push_back(line);
            }
          }
        }
      }
      print_row(name, s);
      all.views += s.views, all.fully_visible += s.fully_visible, all.expected += s.expected;
      all.found += s.found, all.wrong += s.wrong, all.found_unreadable += s.found_unreadable;
      all.dots += s.dots, all.sq += s.sq, all.max = std::max(all.max, s.max);
    }
    print_row("all", all);
    if (misses) {
      std::printf("\nMissed markers (%zu):\n", missed.size());
      for (const std::string& line : missed)
        std::printf("%s\n", line.c_str());
    }
    return 0;
  });
}
