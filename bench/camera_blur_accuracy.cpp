// The detector under one camera effect at a time (issue 15): linear motion blur, defocus and low
// light with gain, on frames of the standard sheet in perspective with exact truth. A measured
// harness (not a benchmark) whose table and plot are docs/accuracy.md's "Cameras that blur".
//
//   build/bench/camera_blur_accuracy [--frames N] [--plot FILE.png] [--save-frames DIR]
//                                    [--details]
//
// Frames: sim::render_planar_f32 (exact area coverage) of the A4 sheet of the marker
// specification, 1280 x 960, f = 1100 px, tilted 0-40 degrees about a random axis, turned at
// random, the smallest marker 55-70 px tall (the default rig's range), front or back face. Every
// frame gets the optics' Gaussian (sigma 0.6 px) and the sensor's noise at gain 1; one effect
// row then changes one thing:
//   - motion: the frame averaged over a straight motion of L px in a random direction, centred
//     (the truth is the exposure's middle);
//   - defocus: a disc of radius R px (exact area coverage);
//   - gain G: the light G times lower and amplified G times: photon noise variance G * grey / 25
//     (a full well of ~6400 electrons at grey 255) and read noise 0.7 G grey levels.
// A marker is expected when wholly inside the frame. A detection is a false id when its id is not
// on the sheet or lies more than 5 px from that marker's true centre. Dot errors are split along
// the frame's motion direction (drawn for every row, so rows share their views) and across it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "papertrack/cli/args.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/image_effects.hpp"
#include "papertrack/sim/planar_render.hpp"
#include "papertrack/sim/planar_view.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"

namespace {

using namespace papertrack;

constexpr const char* kUsage =
    "Usage: camera_blur_accuracy [--frames N] [--plot FILE.png] [--save-frames DIR] [--details]\n"
    "The detector under motion blur, defocus and gain, one effect at a time, on perspective\n"
    "frames of the standard sheet; a markdown table on stdout (docs/accuracy.md).\n"
    "  --frames N        frames per row (default 16, 30 markers each)\n"
    "  --plot FILE       also draw found % and dot error RMS against each effect into a PNG\n"
    "  --save-frames DIR write the first frame of every row as PNG\n"
    "  --details       on stderr: every false id (code, place, nearest true marker) and\n"
    "                    the detector's counts per row (rejections, second pass, deblurring)\n";

constexpr double kPi = 3.14159265358979323846;
constexpr double kOpticsSigmaPx = 0.6;
constexpr double kElectronsPerGrey = 25.0;  // at gain 1
constexpr double kReadNoiseGrey = 0.7;      // at gain 1

enum class Kind { kMotion, kDefocus, kGain };
struct Row {
  Kind kind;
  double level;  // px of motion, px of disc radius, or gain
};

struct Score {
  int expected = 0, found = 0, false_ids = 0, dots = 0;
  double sq_along = 0, sq_across = 0, sum_along = 0;
  double rms_along() const { return dots ? std::sqrt(sq_along / dots) : 0.0; }
  double rms_across() const { return dots ? std::sqrt(sq_across / dots) : 0.0; }
  double rms() const { return dots ? std::sqrt((sq_along + sq_across) / dots) : 0.0; }
  double bias_along() const { return dots ? sum_along / dots : 0.0; }
  double found_percent() const { return expected ? 100.0 * found / expected : 0.0; }
};

struct Frame {
  cv::Mat image;
  std::vector<sim::PlanarMarkerTruth> truth;
  double direction_rad = 0;
};

Frame make_frame(const markers::SheetLayout& layout, const Row& row, int index) {
  std::mt19937 rng(1000u + static_cast<std::uint32_t>(index));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  sim::PinholeCamera camera;
  sim::SheetView view;
  view.face = index % 4 == 3 ? markers::Face::kBack : markers::Face::kFront;
  view.in_plane_deg = 360 * unit(rng);
  view.tilt_deg = 40 * unit(rng);
  view.tilt_axis_deg = 180 * unit(rng);
  const double height_px = 55 + 15 * unit(rng);
  Frame f;
  f.direction_rad = 2 * kPi * unit(rng);
  view = sim::with_min_marker_height(camera, view, layout, height_px);
  const cv::Matx33d h = sim::homography_for_view(camera, view, layout.spec());
  cv::Mat image = sim::render_planar_f32(sim::pattern_of(layout), view.face, h);
  sim::ImageEffects fx;
  fx.blur_sigma_px = kOpticsSigmaPx;
  const double gain = row.kind == Kind::kGain ? row.level : 1.0;
  if (row.kind == Kind::kMotion)
    fx.motion_blur_px = {row.level * std::cos(f.direction_rad),
                         row.level * std::sin(f.direction_rad)};
  if (row.kind == Kind::kDefocus) fx.defocus_radius_px = row.level;
  fx.noise_sigma_grey = kReadNoiseGrey * gain;
  fx.shot_noise_gain = gain / kElectronsPerGrey;
  fx.noise_seed = 7u + static_cast<std::uint32_t>(index);
  sim::apply_effects(image, fx);
  f.image = sim::to_grey8(image);
  f.truth = sim::ground_truth(layout, h, camera.image_size);
  return f;
}

void score_frame(const Frame& f, std::span<const vision::DetectedMarker> found, Score& s,
                 bool list_false_ids) {
  const double ux = std::cos(f.direction_rad), uy = std::sin(f.direction_rad);
  for (const auto& t : f.truth)
    s.expected += t.in_image;
  for (const auto& m : found) {
    const sim::PlanarMarkerTruth* t = nullptr;
    for (const auto& x : f.truth)
      if (x.id == m.id) t = &x;
    if (!t || std::hypot(m.center_px.x - t->center_px.x, m.center_px.y - t->center_px.y) > 5.0) {
      ++s.false_ids;
      if (list_false_ids) {
        double best = 1e9;
        int best_id = -1;
        for (const auto& x : f.truth)
          if (const double d =
                  std::hypot(m.center_px.x - x.center_px.x, m.center_px.y - x.center_px.y);
              d < best)
            best = d, best_id = x.id;
        std::fprintf(stderr, "false id %d (%d %d %d %d) at %.1f %.1f q %.2f; nearest %d %.1f px\n",
                     m.id, m.code.counts[0], m.code.counts[1], m.code.counts[2], m.code.counts[3],
                     m.center_px.x, m.center_px.y, m.quality, best_id, best);
      }
      continue;
    }
    if (!t->in_image) continue;
    ++s.found;
    for (const auto& d : m.dots())
      for (const auto& td : t->dots)
        if (td.bar == d.bar && td.index == d.index) {
          const double ex = d.center_px.x - td.center_px.x, ey = d.center_px.y - td.center_px.y;
          const double along = ex * ux + ey * uy, across = -ex * uy + ey * ux;
          s.sq_along += along * along;
          s.sq_across += across * across;
          s.sum_along += along;
          ++s.dots;
        }
  }
}

const char* kind_name(Kind k) {
  return k == Kind::kMotion ? "motion blur" : k == Kind::kDefocus ? "defocus" : "gain";
}
std::string level_name(const Row& r) {
  char buffer[64];
  if (r.kind == Kind::kGain)
    std::snprintf(buffer, sizeof buffer, "%gx", r.level);
  else
    std::snprintf(buffer, sizeof buffer, "%g px", r.level);
  return buffer;
}

// Three panels (motion, defocus, gain), each with found % (0-100, left scale, filled dots) and
// dot error RMS (0-max, right scale, open squares) against the effect's level.
void draw_plot(const std::vector<Row>& rows, const std::vector<Score>& scores,
               const std::string& path) {
  constexpr int kPanelW = 420, kPanelH = 320, kMarginL = 60, kMarginR = 60, kMarginT = 40,
                kMarginB = 60;
  cv::Mat image(kPanelH, 3 * kPanelW, CV_8UC3, cv::Scalar(255, 255, 255));
  double max_error = 0.1;
  for (const auto& s : scores)
    max_error = std::max(max_error, s.rms());
  max_error = std::ceil(max_error * 10) / 10;
  const cv::Scalar found_colour(160, 90, 20), error_colour(30, 60, 200), axis(60, 60, 60);
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  for (int panel = 0; panel < 3; ++panel) {
    const Kind kind = static_cast<Kind>(panel);
    std::vector<std::pair<double, const Score*>> points;
    for (std::size_t i = 0; i < rows.size(); ++i)
      if (rows[i].kind == kind) points.push_back({rows[i].level, &scores[i]});
    if (points.empty()) continue;
    const int x0 = panel * kPanelW + kMarginL, x1 = (panel + 1) * kPanelW - kMarginR;
    const int y0 = kMarginT, y1 = kPanelH - kMarginB;
    const double lo = points.front().first, hi = points.back().first;
    auto px = [&](double level) {
      return int(x0 + (level - lo) / std::max(1e-9, hi - lo) * (x1 - x0));
    };
    auto py_found = [&](double percent) { return int(y1 - percent / 100.0 * (y1 - y0)); };
    auto py_error = [&](double e) { return int(y1 - e / max_error * (y1 - y0)); };
    cv::rectangle(image, {x0, y0}, {x1, y1}, axis, 1);
    // The 95 % line of the target.
    cv::line(image, {x0, py_found(95)}, {x1, py_found(95)}, cv::Scalar(180, 180, 180), 1);
    for (int k = 0; k <= 4; ++k) {
      const int y = y1 - k * (y1 - y0) / 4;
      cv::putText(image, std::to_string(25 * k), {x0 - 34, y + 5}, font, 0.4, found_colour, 1);
      char label[16];
      std::snprintf(label, sizeof label, "%.2f", max_error * k / 4);
      cv::putText(image, label, {x1 + 6, y + 5}, font, 0.4, error_colour, 1);
    }
    for (const auto& [level, s] : points) {
      Row r{kind, level};
      cv::putText(image, level_name(r), {px(level) - 14, y1 + 18}, font, 0.4, axis, 1);
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      const cv::Point f(px(points[i].first), py_found(points[i].second->found_percent()));
      const cv::Point e(px(points[i].first), py_error(points[i].second->rms()));
      if (i > 0) {
        cv::line(image, {px(points[i - 1].first), py_found(points[i - 1].second->found_percent())},
                 f, found_colour, 2, cv::LINE_AA);
        cv::line(image, {px(points[i - 1].first), py_error(points[i - 1].second->rms())}, e,
                 error_colour, 1, cv::LINE_AA);
      }
      cv::circle(image, f, 4, found_colour, cv::FILLED, cv::LINE_AA);
      cv::rectangle(image, e - cv::Point(3, 3), e + cv::Point(3, 3), error_colour, 1);
    }
    cv::putText(image, kind_name(kind), {x0 + 4, y0 - 12}, font, 0.55, axis, 1, cv::LINE_AA);
    cv::putText(image, "found %", {x0 - 50, y1 + 42}, font, 0.4, found_colour, 1);
    cv::putText(image, "dot RMS px", {x1 - 40, y1 + 42}, font, 0.4, error_colour, 1);
  }
  if (!cv::imwrite(path, image)) throw std::runtime_error("cannot write " + path);
}

}  // namespace

int main(int argc, char** argv) {
  return cli::run_main("camera_blur_accuracy", [&] {
    const cli::Args args(argc, argv, {"--frames", "--plot", "--save-frames"}, {"--details"});
    if (args.help()) {
      std::printf("%s", kUsage);
      return 0;
    }
    if (!args.positional().empty())
      throw cli::UsageError("unexpected argument '" + args.positional().front() + "'");
    const int frames = args.integer("--frames", 16, 1, 1000);
    const auto layout = markers::SheetLayout::make({});
    std::vector<Row> rows;
    for (double l : {0.0, 3.0, 6.0, 10.0})
      rows.push_back({Kind::kMotion, l});
    for (double r : {0.0, 1.0, 2.0, 3.0})
      rows.push_back({Kind::kDefocus, r});
    for (double g : {1.0, 2.0, 4.0, 8.0})
      rows.push_back({Kind::kGain, g});
    const auto save_dir = args.value("--save-frames");
    if (save_dir) std::filesystem::create_directories(*save_dir);
    vision::MarkerDetector detector;
    std::vector<Score> scores;
    std::printf(
        "| effect | level | markers found | found | false ids | dot RMS along | dot RMS across | "
        "dot mean along |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const Row& row : rows) {
      Score s;
      vision::DetectionStats rejected;
      for (int i = 0; i < frames; ++i) {
        const Frame f = make_frame(layout, row, i);
        if (save_dir && i == 0) {
          const std::string name = std::string(kind_name(row.kind)) + "_" + level_name(row);
          std::string file;
          for (char c : name)
            file.push_back(c == ' ' ? '_' : c);
          cv::imwrite((std::filesystem::path(*save_dir) / (file + ".png")).string(), f.image);
        }
        score_frame(f, detector.detect(vision::view_of(f.image)), s, args.has("--details"));
        rejected += detector.last_stats();
      }
      scores.push_back(s);
      if (args.has("--details"))
        std::fprintf(
            stderr,
            "candidates %d: too_small %d bar_order %d bar_spacing %d bar_shape %d "
            "marker_size %d low_contrast %d dot_place %d dot_slots %d; second pass %d regions, "
            "%d markers; deblurred %d regions, %d markers\n",
            rejected.candidates, rejected.too_small, rejected.bar_order, rejected.bar_spacing,
            rejected.bar_shape, rejected.marker_size, rejected.low_contrast, rejected.dot_place,
            rejected.dot_slots, rejected.second_pass_regions, rejected.second_pass_accepted,
            rejected.deblurred_regions, rejected.deblurred_accepted);
      std::printf("| %s | %s | %d of %d | %.1f %% | %d | %.3f px | %.3f px | %+.3f px |\n",
                  kind_name(row.kind), level_name(row).c_str(), s.found, s.expected,
                  s.found_percent(), s.false_ids, s.rms_along(), s.rms_across(), s.bias_along());
      std::fflush(stdout);
    }
    if (const auto plot = args.value("--plot")) draw_plot(rows, scores, *plot);
    return 0;
  });
}
