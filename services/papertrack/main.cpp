// papertrack: the umbrella command. `papertrack demo` is the README's main job
// (docs/services/papertrack.md).
//
// For now the demo shows the vision pipeline end to end on a synthetic camera frame: it prints
// the sheet, photographs it (a rendered 1280 x 960 view in perspective with blur, noise and
// uneven light), detects the markers, checks them against the ground truth, and writes the
// pictures a person would look at.

#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "launch.hpp"
#include "papertrack/cli/args.hpp"
#include "papertrack/markers/sheet_files.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/image_effects.hpp"
#include "papertrack/sim/planar_render.hpp"
#include "papertrack/sim/planar_view.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/overlay.hpp"

namespace {

using namespace papertrack;

constexpr std::string_view kUsage = R"(Usage: papertrack demo [--out DIR] [--seed N]
       papertrack launch FILE [--host NAME] [--duration S] [--log-dir DIR]
launch starts the services of a launch plan (deploy/launch/*.json) meant for host NAME (default
"local"), restarts them by their policy, and stops them all on Ctrl-C, SIGTERM or after S seconds.
demo runs the main job on the synthetic world: writes the printable sheet to DIR/sheet, renders a
camera frame of it (DIR/frame.png), detects the markers, compares them with the ground truth, and
writes DIR/overlay.png with the detections drawn. DIR defaults to ./out/demo.
)";

int demo(const cli::Args& args) {
  const std::filesystem::path out = args.value("--out").value_or("out/demo");
  const auto seed = static_cast<std::uint32_t>(args.integer("--seed", 1, 0, 1 << 30));
  std::filesystem::create_directories(out);

  // 1. The sheet, as it would be printed.
  const markers::SheetLayout layout = markers::SheetLayout::make({});
  markers::write_sheet_files(layout, out / "sheet", markers::kDefaultDpi);
  std::cout << "sheet: " << layout.markers().size() << " markers, " << layout.unit_mm()
            << " mm units -> " << (out / "sheet").string() << "\n";

  // 2. A camera's view of it: tilted, turned, with optics and sensor effects.
  const sim::PinholeCamera camera;
  sim::SheetView view;
  view.in_plane_deg = 20.0 + (seed % 7) * 10.0;
  view.tilt_deg = 35.0;
  view.tilt_axis_deg = 30.0;
  view = sim::with_min_marker_height(camera, view, layout, 60.0);
  const cv::Matx33d image_H_paper = sim::homography_for_view(camera, view, layout.spec());
  cv::Mat frame = sim::render_planar_f32(sim::pattern_of(layout), view.face, image_H_paper);
  sim::ImageEffects effects;
  effects.blur_sigma_px = 0.7;
  effects.noise_sigma_grey = 3.0;
  effects.illumination = {1.6, 30.0};
  effects.noise_seed = seed;
  sim::apply_effects(frame, effects);
  const cv::Mat grey = sim::to_grey8(frame);
  cv::imwrite((out / "frame.png").string(), grey);

  // 3. Detection, timed as the detector reports it (median of repeated runs).
  vision::MarkerDetector detector;
  const vision::GreyImageView image{grey.data, grey.cols, grey.rows,
                                    static_cast<std::ptrdiff_t>(grey.step)};
  std::vector<double> totals;
  std::span<const vision::DetectedMarker> found;
  for (int k = 0; k < 51; ++k) {
    found = detector.detect(image);
    totals.push_back(detector.last_times().total_ms);
  }
  std::nth_element(totals.begin(), totals.begin() + 25, totals.end());

  // 4. Against the ground truth.
  const auto truth = sim::ground_truth(layout, image_H_paper, camera.image_size);
  std::set<int> expected;
  for (const auto& t : truth)
    if (t.in_image) expected.insert(t.id);
  int correct = 0, wrong = 0;
  double squared = 0;
  int dots = 0;
  for (const auto& m : found) {
    const auto it =
        std::find_if(truth.begin(), truth.end(), [&](const auto& t) { return t.id == m.id; });
    if (it == truth.end()) {
      ++wrong;
      continue;
    }
    ++correct;
    for (const auto& d : m.dots())
      for (const auto& td : it->dots)
        if (td.bar == d.bar && td.index == d.index) {
          squared += std::pow(d.center_px.x - td.center_px.x, 2) +
                     std::pow(d.center_px.y - td.center_px.y, 2);
          ++dots;
        }
  }
  std::cout << "frame: 1280x960, smallest marker "
            << sim::min_marker_height_px(image_H_paper, layout) << " px -> "
            << (out / "frame.png").string() << "\n";
  std::cout << "detected " << correct << " of " << expected.size() << " markers, " << wrong
            << " wrong ids, dot error " << (dots ? std::sqrt(squared / dots) : 0.0)
            << " px RMS over " << dots << " dots, " << totals[25] << " ms per frame (median)\n";
  for (const auto& m : found)
    std::cout << "  id " << m.id << " " << markers::to_string(m.code) << " "
              << markers::to_string(m.face) << " at (" << m.center_px.x << ", " << m.center_px.y
              << ") quality " << m.quality << "\n";
  cv::imwrite((out / "overlay.png").string(), vision::draw_detections(grey, found));
  std::cout << "overlay -> " << (out / "overlay.png").string() << "\n";
  return correct == static_cast<int>(expected.size()) && wrong == 0 ? 0 : 1;
}

int run(int argc, char** argv) {
  if (argc < 2 || std::string_view(argv[1]) == "--help" || std::string_view(argv[1]) == "-h") {
    std::cout << kUsage;
    return argc < 2 ? 2 : 0;
  }
  const std::string_view verb = argv[1];
  if (verb == "launch") {
    const cli::Args args(argc - 1, argv + 1, launcher::kLaunchFlags);
    if (args.help()) {
      std::cout << kUsage;
      return 0;
    }
    return launcher::launch(args);
  }
  const cli::Args args(argc - 1, argv + 1, {"--out", "--seed"});
  if (args.help()) {
    std::cout << kUsage;
    return 0;
  }
  if (!args.positional().empty())
    throw cli::UsageError("unexpected argument " + args.positional()[0]);
  if (verb == "demo") return demo(args);
  throw cli::UsageError("unknown command '" + std::string(verb) + "'");
}

}  // namespace

int main(int argc, char** argv) {
  return papertrack::cli::run_main("papertrack", [&] { return run(argc, argv); });
}
