// papertrack-calibrate: a camera rig calibrated from views of the marker sheet
// (docs/calibration.md, docs/services/calibrate.md). Frames in (image sets or sequence folders, as
// papertrack-reconstruct reads them), a rig folder (docs/rig.md) and a report out.
//
// Exit codes: 0 success, 1 the calibration failed or the data cannot support it (one line on
// stderr says why), 2 usage error.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "../reconstruct/frame_sets.hpp"
#include "papertrack/calibration/rig_calibration.hpp"
#include "papertrack/cli/args.hpp"
#include "papertrack/estimation/from_detections.hpp"
#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/text/natural_order.hpp"
#include "papertrack/vision/image_io.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"

namespace {

namespace fs = std::filesystem;
namespace cli = papertrack::cli;
namespace calibration = papertrack::calibration;
namespace geometry = papertrack::geometry;
namespace markers = papertrack::markers;
namespace reconstruct = papertrack::reconstruct;
namespace text = papertrack::text;
namespace vision = papertrack::vision;
namespace estimation = papertrack::estimation;
using nlohmann::json;

constexpr const char* kUsage =
    "Usage: papertrack-calibrate --out DIR [--layout FILE] [--table NAME] [--intrinsics DIR]\n"
    "                            [--fix-distortion TERMS] [--json] FRAMES...\n"
    "Calibrates every camera's intrinsics and pose in one world frame from views of the marker\n"
    "sheet (held flat, on a board or on the table) in many poses (docs/calibration.md).\n"
    "  FRAMES             image-set folders (<camera>.png|.jpg|... files, one frame) or sequence\n"
    "                     folders (<camera>/ sub-folders of frames, as papertrack-sim writes)\n"
    "  --out DIR          the rig folder to write (docs/rig.md), with coverage_<camera>.png\n"
    "                     pictures and calibration_report.json\n"
    "  --layout FILE      the sheet's layout.json (default: the standard A4 5 x 6 sheet)\n"
    "  --table NAME       the frame (image-set folder, or sequence frame such as 000000) in which\n"
    "                     the sheet lies flat on the table: it defines the world (z = 0, the\n"
    "                     sheet's centre the origin, its long edge x). Default: the first\n"
    "                     camera's frame\n"
    "  --intrinsics DIR   take the intrinsics from this rig folder; solve only for poses\n"
    "  --fix-distortion TERMS  keep these distortion terms at 0, e.g. k3 or p1,p2,k3\n"
    "  --json             print the report as one JSON document\n"
    "Exit: 0 calibrated, 1 the data cannot support a calibration (the reason on stderr), 2 bad\n"
    "command line.\n";

// The cameras of the frames, when no rig names them: a sequence's camera folders (those holding
// images), else an image set's file stems.
std::set<std::string> cameras_in(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw std::runtime_error(folder.string() +
                             ": not a folder (expected an image set or a sequence)");
  std::set<std::string> sub, files;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.is_directory()) {
      for (const auto& inner : fs::directory_iterator(entry.path(), ec))
        if (inner.is_regular_file() && reconstruct::is_image_file(inner.path())) {
          sub.insert(entry.path().filename().string());
          break;
        }
    } else if (entry.is_regular_file() && reconstruct::is_image_file(entry.path())) {
      files.insert(entry.path().stem().string());
    }
  }
  return sub.empty() ? files : sub;
}

calibration::FixedDistortion fixed_terms(const std::string& list) {
  calibration::FixedDistortion fixed;
  std::stringstream in(list);
  std::string term;
  while (std::getline(in, term, ',')) {
    if (term == "k1")
      fixed.k1 = true;
    else if (term == "k2")
      fixed.k2 = true;
    else if (term == "p1")
      fixed.p1 = true;
    else if (term == "p2")
      fixed.p2 = true;
    else if (term == "k3")
      fixed.k3 = true;
    else
      throw cli::UsageError("--fix-distortion: unknown term '" + term + "' (k1, k2, p1, p2, k3)");
  }
  return fixed;
}

// The frame --table names: its full name, or its last path part (a sequence frame's stem, an
// image set's folder name).
std::size_t table_frame(const std::vector<reconstruct::FrameSet>& frames, const std::string& name) {
  std::vector<std::size_t> hits;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const fs::path path(frames[f].name);
    if (frames[f].name == name || path.filename().string() == name ||
        fs::path(name).lexically_normal() == path.lexically_normal())
      hits.push_back(f);
  }
  if (hits.empty()) throw std::runtime_error("--table " + name + ": no frame of that name");
  if (hits.size() > 1)
    throw std::runtime_error("--table " + name + ": names " + std::to_string(hits.size()) +
                             " frames (" + frames[hits[0]].name + ", " + frames[hits[1]].name +
                             "); give the full name");
  return hits.front();
}

void draw_coverage(const calibration::CameraReport& camera, const fs::path& file) {
  // A quarter-size picture of the image area: the dots used, on a grey ground with a thirds grid.
  constexpr double kScale = 0.25;
  const int w = std::max(1, static_cast<int>(camera.width_px * kScale));
  const int h = std::max(1, static_cast<int>(camera.height_px * kScale));
  cv::Mat picture(h, w, CV_8UC3, cv::Scalar(60, 60, 60));
  for (int i = 1; i < 3; ++i) {
    cv::line(picture, {w * i / 3, 0}, {w * i / 3, h - 1}, cv::Scalar(100, 100, 100));
    cv::line(picture, {0, h * i / 3}, {w - 1, h * i / 3}, cv::Scalar(100, 100, 100));
  }
  for (const Eigen::Vector2d& p : camera.dot_pixels_px)
    cv::circle(picture,
               {static_cast<int>(std::lround(p.x() * kScale)),
                static_cast<int>(std::lround(p.y() * kScale))},
               1, cv::Scalar(80, 220, 80), cv::FILLED);
  if (!cv::imwrite(file.string(), picture))
    throw std::runtime_error(file.string() + ": cannot write");
}

json deviations_json(const calibration::ParameterDeviations& d) {
  return {{"fx_px", d.fx_px},
          {"fy_px", d.fy_px},
          {"cx_px", d.cx_px},
          {"cy_px", d.cy_px},
          {"k1", d.k1},
          {"k2", d.k2},
          {"p1", d.p1},
          {"p2", d.p2},
          {"k3", d.k3},
          {"position_mm", {d.position_mm.x(), d.position_mm.y(), d.position_mm.z()}},
          {"rotation_deg", {d.rotation_deg.x(), d.rotation_deg.y(), d.rotation_deg.z()}}};
}

json report_json(const calibration::CalibrationResult& result, std::size_t frames,
                 const fs::path& out, double seconds) {
  json doc;
  doc["rig"] = out.string();
  doc["world_frame"] = result.world_frame;
  doc["frames"] = frames;
  doc["reprojection_rms_px"] = result.reprojection_rms_px;
  doc["iterations"] = result.iterations;
  doc["seconds"] = seconds;
  doc["warnings"] = result.warnings;
  doc["cameras"] = json::array();
  for (std::size_t c = 0; c < result.cameras.size(); ++c) {
    const calibration::CameraReport& r = result.cameras[c];
    const geometry::PinholeCamera& camera = result.rig[c];
    const geometry::CameraIntrinsics& k = camera.intrinsics();
    const Eigen::Vector3d p = camera.position_world();
    doc["cameras"].push_back(
        {{"camera_id", r.camera_id},
         {"reprojection_rms_px", r.reprojection_rms_px},
         {"reprojection_max_px", r.reprojection_max_px},
         {"views", r.views},
         {"dots", r.dots},
         {"outlier_dots", r.outlier_dots},
         {"coverage", r.coverage},
         {"max_tilt_between_views_deg", r.max_tilt_between_views_deg},
         {"intrinsics",
          {{"fx_px", k.fx},
           {"fy_px", k.fy},
           {"cx_px", k.cx},
           {"cy_px", k.cy},
           {"distortion",
            {k.distortion.k1, k.distortion.k2, k.distortion.p1, k.distortion.p2,
             k.distortion.k3}}}},
         {"position_m", {p.x(), p.y(), p.z()}},
         {"standard_deviations", deviations_json(r.deviations)},
         {"coverage_image", (out / ("coverage_" + r.camera_id + ".png")).string()},
         {"warnings", r.warnings}});
  }
  return doc;
}

void print_text(const calibration::CalibrationResult& result, std::size_t frames,
                const fs::path& out, double seconds) {
  std::printf(
      "papertrack-calibrate: %zu cameras, %zu frames, world frame: %s, RMS %.3f px, %.1f s\n",
      result.cameras.size(), frames, result.world_frame.c_str(), result.reprojection_rms_px,
      seconds);
  std::printf("%-8s %5s %6s %8s %8s %9s %9s %8s %8s %9s\n", "camera", "views", "dots", "rms_px",
              "max_px", "fx_px", "sd_fx", "sd_cx", "sd_pos", "coverage");
  for (std::size_t c = 0; c < result.cameras.size(); ++c) {
    const auto& r = result.cameras[c];
    std::printf("%-8s %5d %6d %8.3f %8.3f %9.2f %9.3f %8.3f %6.3fmm %8.0f%%\n", r.camera_id.c_str(),
                r.views, r.dots, r.reprojection_rms_px, r.reprojection_max_px,
                result.rig[c].intrinsics().fx, r.deviations.fx_px, r.deviations.cx_px,
                r.deviations.position_mm.norm(), 100 * r.coverage);
  }
  for (const auto& r : result.cameras)
    for (const auto& w : r.warnings)
      std::printf("warning: %s: %s\n", r.camera_id.c_str(), w.c_str());
  for (const auto& w : result.warnings)
    std::printf("warning: %s\n", w.c_str());
  std::printf("rig written to %s\n", out.string().c_str());
}

int run(const cli::Args& args) {
  const auto started = std::chrono::steady_clock::now();
  const fs::path out = args.required("--out");
  if (out.empty()) throw cli::UsageError("--out needs a folder name");
  if (args.positional().empty())
    throw cli::UsageError("no FRAMES: give image-set or sequence folders");
  calibration::CalibrationOptions options;
  if (const auto terms = args.value("--fix-distortion"))
    options.fixed_distortion = fixed_terms(*terms);
  const std::optional<std::string> table = args.value("--table");
  if (table && table->empty()) throw cli::UsageError("--table needs a frame name");
  const auto layout_file = args.value("--layout");
  if (layout_file && layout_file->empty()) throw cli::UsageError("--layout needs a file name");
  const auto intrinsics_dir = args.value("--intrinsics");
  if (intrinsics_dir && intrinsics_dir->empty())
    throw cli::UsageError("--intrinsics needs a folder");

  const markers::SheetLayout layout =
      layout_file ? markers::SheetLayout::read_file(*layout_file) : markers::SheetLayout::make({});
  std::optional<geometry::CameraRig> known;
  std::vector<std::string> ids;
  if (intrinsics_dir) {
    known = geometry::load_rig(*intrinsics_dir);
    for (const auto& camera : known->cameras())
      ids.push_back(camera.id());
  } else {
    std::set<std::string> found;
    for (const auto& argument : args.positional())
      for (const auto& id : cameras_in(argument))
        found.insert(id);
    ids.assign(found.begin(), found.end());
    std::sort(ids.begin(), ids.end(), text::natural_less);
    for (const auto& id : ids)
      if (!geometry::is_valid_camera_id(id))
        throw std::runtime_error("'" + id + "' is not a usable camera id ([A-Za-z0-9_.-])");
  }
  if (ids.empty())
    throw std::runtime_error("no frames: no image of any camera in the FRAMES given");

  std::vector<reconstruct::FrameSet> frames;
  for (const auto& argument : args.positional()) {
    auto sets = reconstruct::frame_sets_of(argument, ids);
    frames.insert(frames.end(), sets.begin(), sets.end());
  }
  if (table) options.table_frame = table_frame(frames, *table);

  calibration::CalibrationProblem problem;
  problem.sheet_width_mm = layout.spec().width_mm;
  problem.sheet_height_mm = layout.spec().height_mm;
  problem.camera_ids = ids;
  vision::MarkerDetector detector;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    problem.frame_names.push_back(frames[f].name);
    for (std::size_t c = 0; c < ids.size(); ++c) {
      const auto it = frames[f].images.find(ids[c]);
      if (it == frames[f].images.end()) continue;
      const auto image = vision::read_grey_image(it->second.string());
      if (!image.ok()) throw std::runtime_error(it->second.string() + ": " + image.error);
      const auto found = detector.detect(vision::view_of(image.image));
      calibration::SheetView view{
          c, f, image.image.cols, image.image.rows,
          estimation::make_observations(layout, estimation::pixels_from_detections(c, found))};
      if (!view.markers.empty()) problem.views.push_back(std::move(view));
    }
  }
  if (known) {
    std::vector<geometry::CameraIntrinsics> intrinsics;
    for (const auto& camera : known->cameras())
      intrinsics.push_back(camera.intrinsics());
    options.known_intrinsics = intrinsics;
    options.frame_rate_hz = known->cameras().front().frame_rate_hz();
  }

  calibration::CalibrationResult result = calibration::calibrate_rig(problem, options);
  geometry::save_rig(result.rig, out);
  for (const auto& camera : result.cameras)
    draw_coverage(camera, out / ("coverage_" + camera.camera_id + ".png"));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const json doc = report_json(result, frames.size(), out, seconds);
  std::ofstream report(out / "calibration_report.json");
  report << doc.dump(1) << "\n";
  if (!report)
    throw std::runtime_error((out / "calibration_report.json").string() + ": cannot write");
  if (args.has("--json")) {
    std::cout << doc.dump(1) << "\n";
  } else {
    print_text(result, frames.size(), out, seconds);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("papertrack-calibrate", [&] {
    const cli::Args args(argc, argv,
                         {"--out", "--layout", "--table", "--intrinsics", "--fix-distortion"},
                         {"--json"});
    if (args.help()) {
      std::cout << kUsage;
      return 0;
    }
    return run(args);
  });
}
