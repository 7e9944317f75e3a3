// papertrack-detect: finds the paper's markers in image files (docs/services/detect.md).
//
// Every image is reported, also when another one fails; the exit status is 1 if any image had an
// error, 2 for a bad command line.

#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "detection_json.hpp"
#include "papertrack/cli/args.hpp"
#include "papertrack/stats/percentile.hpp"
#include "papertrack/vision/image_io.hpp"
#include "papertrack/vision/local_threshold.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "papertrack/vision/overlay.hpp"

namespace {

using namespace papertrack;

constexpr std::string_view kUsage = R"(Usage: papertrack-detect [options] IMAGE...
Detects the paper's hierarchical markers in grey (or colour, or 16-bit) images.
  --json            print one JSON document (see docs/services/detect.md)
  --overlay OUT     write a picture of the detections: OUT for one image; with several images,
                    OUT with -K inserted before the extension for the K-th image (0-based)
  --repeat N        detect N times per image and report the median stage times (default 1)
  --radius R        threshold window half size in pixels, 0 = automatic (default 0)
  --offset G        threshold offset, light when I > local mean + G (default 2)
  --flat-offset F   offset where the local window is flat, against a wide mean (default 8)
  --min-contrast C  grey levels between a marker's body and its bars (default 16)
  --no-median       skip the 3x3 median filter
)";

vision::StageTimes median_times(const std::vector<vision::StageTimes>& runs) {
  auto pick = [&](double vision::StageTimes::*field) {
    std::vector<double> v;
    for (const auto& r : runs)
      v.push_back(r.*field);
    return stats::median(v);
  };
  return {pick(&vision::StageTimes::threshold_ms), pick(&vision::StageTimes::median_ms),
          pick(&vision::StageTimes::regions_ms), pick(&vision::StageTimes::identify_ms),
          pick(&vision::StageTimes::total_ms)};
}

std::string overlay_path(const std::string& out, std::size_t index, std::size_t count) {
  if (count == 1) return out;
  const std::filesystem::path p(out);
  return (p.parent_path() /
          (p.stem().string() + "-" + std::to_string(index) + p.extension().string()))
      .string();
}

int run(int argc, char** argv) {
  const cli::Args args(
      argc, argv,
      {"--overlay", "--repeat", "--radius", "--offset", "--flat-offset", "--min-contrast"},
      {"--json", "--no-median"});
  if (args.help()) {
    std::cout << kUsage;
    return 0;
  }
  if (args.positional().empty()) throw cli::UsageError("no IMAGE given");
  vision::DetectorOptions options;
  options.threshold.radius_px = args.integer("--radius", 0, 0, vision::kMaxThresholdRadius);
  options.threshold.offset = args.number("--offset", options.threshold.offset, -255, 255);
  options.threshold.flat_offset =
      args.number("--flat-offset", options.threshold.flat_offset, -255, 255);
  options.min_contrast = args.number("--min-contrast", options.min_contrast, 0, 255);
  options.median = !args.has("--no-median");
  const int repeat = args.integer("--repeat", 1, 1, 100000);
  const bool json = args.has("--json");
  const auto overlay = args.value("--overlay");

  vision::MarkerDetector detector(options);
  nlohmann::json images = nlohmann::json::array();
  bool any_error = false;
  const auto& paths = args.positional();
  for (std::size_t k = 0; k < paths.size(); ++k) {
    const std::string& path = paths[k];
    nlohmann::json entry = {{"path", path},
                            {"width", 0},
                            {"height", 0},
                            {"error", nullptr},
                            {"markers", nlohmann::json::array()}};
    auto report_error = [&](const std::string& message) {
      std::cerr << "papertrack-detect: " << path << ": " << message << "\n";
      entry["error"] = message;
      any_error = true;
    };
    const vision::GreyImageResult loaded = vision::read_grey_image(path);
    if (!loaded.ok()) {
      report_error(loaded.error);
      images.push_back(entry);
      continue;
    }
    const cv::Mat& image = loaded.image;
    entry["width"] = image.cols;
    entry["height"] = image.rows;
    const vision::GreyImageView view = vision::view_of(image);
    std::vector<vision::StageTimes> runs;
    std::span<const vision::DetectedMarker> found;
    for (int r = 0; r < repeat; ++r) {
      found = detector.detect(view);
      runs.push_back(detector.last_times());
    }
    const vision::StageTimes times = median_times(runs);
    for (const auto& m : found)
      entry["markers"].push_back(detect::marker_json(m));
    entry["timing_ms"] = detect::timing_json(times);
    if (!json) {
      std::cout << path << ": " << found.size() << " markers, " << image.cols << "x" << image.rows
                << ", " << times.total_ms << " ms\n";
      for (const auto& m : found)
        std::cout << "  id " << m.id << " " << markers::to_string(m.code) << " "
                  << markers::to_string(m.face) << " at (" << m.center_px.x << ", " << m.center_px.y
                  << "), " << m.dot_count << " dots, quality " << m.quality << "\n";
    }
    if (overlay) {
      const std::string out = overlay_path(*overlay, k, paths.size());
      bool written = false;
      try {
        written = cv::imwrite(out, vision::draw_detections(image, found));
      } catch (const cv::Exception&) {
      }
      if (!written) report_error("cannot write overlay " + out);
    }
    images.push_back(entry);
  }
  if (json) std::cout << nlohmann::json{{"images", images}}.dump() << "\n";
  return any_error ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  return papertrack::cli::run_main("papertrack-detect", [&] { return run(argc, argv); });
}
