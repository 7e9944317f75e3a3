// papertrack-reconstruct: the tracker offline (docs/services/reconstruct.md). Frames of a
// calibrated rig in, the paper model's state after each frame out: detection, 3D estimation and
// the chosen model, exactly as the modeller service runs them, without DDS.
//
// Every frame is reported, also when an image of it fails; the exit status is 1 if any image
// could not be used, 2 for a bad command line.

#include <fstream>
#include <iostream>
#include <sstream>

#include "frame_sets.hpp"
#include "papertrack/cli/args.hpp"
#include "papertrack/estimation/from_detections.hpp"
#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/tracking/tracker.hpp"
#include "papertrack/vision/image_io.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "state_json.hpp"

namespace {

using namespace papertrack;

constexpr std::string_view kUsage =
    R"(Usage: papertrack-reconstruct --rig DIR --model softmax|physics|isometric [options] FRAMES...
Tracks the sheet through FRAMES with the chosen paper model and reports the model after each
frame. A FRAMES argument is an image set (a folder of <camera>.png files, one per camera of the
rig) or a sequence folder as papertrack-sim render writes it (<camera>/000000.png, ...).
  --rig DIR       the rig's calibration folder (docs/rig.md)
  --model NAME    softmax, physics or isometric
  --layout FILE   the sheet's layout.json (default: the standard A4 5 x 6 sheet)
  --rate HZ       frame rate, for the frames' times (default: the rig's)
  --json          one JSON document on stdout (docs/services/reconstruct.md)
)";

int run(int argc, char** argv) {
  const cli::Args args(argc, argv, {"--rig", "--model", "--layout", "--rate"}, {"--json"});
  if (args.help()) {
    std::cout << kUsage;
    return 0;
  }
  const std::string model_name = args.required("--model");
  const auto kind = models::model_kind_from_name(model_name);
  if (!kind)
    throw cli::UsageError("--model must be softmax, physics or isometric, got '" + model_name +
                          "'");
  const std::string rig_dir = args.required("--rig");
  if (args.positional().empty()) throw cli::UsageError("no FRAMES given");
  const bool json_out = args.has("--json");

  const geometry::CameraRig rig = geometry::load_rig(rig_dir);
  const auto layout_file = args.value("--layout");
  const auto layout =
      layout_file ? markers::SheetLayout::read_file(*layout_file) : markers::SheetLayout::make({});
  const double rig_rate = rig.cameras().front().frame_rate_hz();
  const double rate_hz = args.number("--rate", rig_rate > 0 ? rig_rate : 15.0, 0.1, 1000.0);
  std::vector<std::string> ids;
  for (const auto& camera : rig.cameras())
    ids.push_back(camera.id());

  std::vector<reconstruct::FrameSet> frames;
  for (const auto& argument : args.positional()) {
    auto sets = reconstruct::frame_sets_of(argument, ids);
    frames.insert(frames.end(), sets.begin(), sets.end());
  }

  tracking::TrackerOptions options;
  options.model = *kind;
  // Every camera of a frame is filmed at the frame's time: all take part in its update.
  options.max_data_age_s = 0.5 / rate_hz;
  tracking::PaperTracker tracker(rig.cameras(), layout, options);
  vision::MarkerDetector detector;

  int failures = 0;
  nlohmann::json out_frames = nlohmann::json::array();
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const double t_s = static_cast<double>(k) / rate_hz;
    int cameras_used = 0;
    for (std::size_t c = 0; c < rig.size(); ++c) {
      const auto it = frames[k].images.find(ids[c]);
      if (it == frames[k].images.end()) continue;
      const auto image = vision::read_grey_image(it->second.string());
      if (!image.ok()) {
        std::cerr << "papertrack-reconstruct: " << it->second.string() << ": " << image.error
                  << "\n";
        ++failures;
        continue;
      }
      const auto& camera = rig.cameras()[c];
      if (image.image.cols != camera.intrinsics().width_px ||
          image.image.rows != camera.intrinsics().height_px) {
        std::cerr << "papertrack-reconstruct: " << it->second.string() << ": image is "
                  << image.image.cols << "x" << image.image.rows << ", camera " << ids[c] << " is "
                  << camera.intrinsics().width_px << "x" << camera.intrinsics().height_px << "\n";
        ++failures;
        continue;
      }
      const auto found = detector.detect(vision::view_of(image.image));
      tracker.deliver(c, t_s, estimation::pixels_from_detections(c, found));
      ++cameras_used;
    }
    const models::PaperState& state = tracker.state();
    if (json_out) {
      nlohmann::json f = reconstruct::state_to_json(state, layout);
      f["name"] = frames[k].name;
      f["cameras"] = cameras_used;
      out_frames.push_back(std::move(f));
      continue;
    }
    int seen = 0;
    for (const auto& m : state.markers)
      seen += m.seen ? 1 : 0;
    std::cout << frames[k].name << ": " << seen << " of " << layout.markers().size()
              << " markers seen by " << cameras_used << " cameras, "
              << (state.initialised ? std::string(markers::to_string(state.face_up)) + " face up"
                                    : std::string("no model yet"))
              << ", residual " << state.residual_rms_m * 1e3 << " mm, update "
              << state.update_duration_s * 1e3 << " ms" << (state.stale ? ", stale" : "") << "\n";
  }
  if (json_out) std::cout << nlohmann::json{{"frames", out_frames}}.dump() << "\n";
  return failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  return papertrack::cli::run_main("papertrack-reconstruct", [&] { return run(argc, argv); });
}
