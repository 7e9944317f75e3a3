// Detector accuracy over a grid of viewing conditions, against the renderer's exact ground truth:
// a measured harness (not a benchmark) whose table is docs/accuracy.md's 2D section.
//
//   build/bench/detector_accuracy            (markdown table on stdout)
#include <cstdio>
#include <string>
#include <vector>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/image_effects.hpp"
#include "papertrack/sim/planar_render.hpp"
#include "papertrack/sim/planar_view.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"

namespace {

using namespace papertrack;

struct Condition {
  std::string name;
  markers::Face face;
  double in_plane_deg, tilt_deg, tilt_axis_deg, min_marker_px;
  sim::ImageEffects effects;
};

struct Score {
  int expected = 0, found = 0, wrong = 0, dots = 0;
  double sq = 0, max = 0;
};

Score measure(const Condition& c, const markers::SheetLayout& layout, std::uint32_t seed) {
  sim::PinholeCamera camera;
  camera.focal_px = c.tilt_deg > 40 ? 2200 : 1100;  // a longer lens keeps steep views in frame
  sim::SheetView view;
  view.face = c.face;
  view.in_plane_deg = c.in_plane_deg;
  view.tilt_deg = c.tilt_deg;
  view.tilt_axis_deg = c.tilt_axis_deg;
  view = sim::with_min_marker_height(camera, view, layout, c.min_marker_px);
  const cv::Matx33d h = sim::homography_for_view(camera, view, layout.spec());
  cv::Mat f = sim::render_planar_f32(sim::pattern_of(layout), c.face, h);
  sim::ImageEffects fx = c.effects;
  fx.noise_seed = seed;
  sim::apply_effects(f, fx);
  const cv::Mat image = sim::to_grey8(f);
  const auto truth = sim::ground_truth(layout, h, camera.image_size);
  vision::MarkerDetector detector;
  const auto found = detector.detect(vision::view_of(image));
  Score s;
  for (const auto& t : truth)
    s.expected += t.in_image;
  for (const auto& m : found) {
    const sim::PlanarMarkerTruth* t = nullptr;
    for (const auto& x : truth)
      if (x.id == m.id) t = &x;
    if (!t || !t->in_image) {
      s.wrong += !t;
      continue;
    }
    ++s.found;
    for (const auto& d : m.dots())
      for (const auto& td : t->dots)
        if (td.bar == d.bar && td.index == d.index) {
          const double e =
              std::hypot(d.center_px.x - td.center_px.x, d.center_px.y - td.center_px.y);
          s.sq += e * e;
          s.max = std::max(s.max, e);
          ++s.dots;
        }
  }
  return s;
}

}  // namespace

int main() {
  const auto layout = markers::SheetLayout::make({});
  using F = markers::Face;
  const sim::ImageEffects none{};
  auto fx = [](double blur, double noise, double light) {
    sim::ImageEffects e;
    e.blur_sigma_px = blur;
    e.noise_sigma_grey = noise;
    e.illumination = {light, 30.0};
    return e;
  };
  const std::vector<Condition> conditions = {
      {"facing, 40 px markers", F::kFront, 12, 0, 0, 40, none},
      {"facing, 60 px", F::kFront, 12, 0, 0, 60, none},
      {"facing, 120 px", F::kFront, 12, 0, 0, 120, none},
      {"back face, 60 px", F::kBack, 12, 0, 0, 60, none},
      {"turned 45 deg, 60 px", F::kFront, 45, 0, 0, 60, none},
      {"tilted 30 deg, 60 px", F::kFront, 20, 30, 60, 60, none},
      {"tilted 45 deg, 70 px", F::kFront, 20, 45, 60, 70, none},
      {"tilted 60 deg, 90 px", F::kFront, 20, 60, 90, 90, none},
      {"blur 1 px, 50 px", F::kFront, 33, 35, 60, 50, fx(1.0, 0, 1)},
      {"noise 8, 50 px", F::kFront, 33, 35, 60, 50, fx(0, 8, 1)},
      {"light 2:1, 50 px", F::kFront, 33, 35, 60, 50, fx(0, 0, 2)},
      {"blur 1 + noise 8 + light 2:1, 60 px", F::kFront, 33, 35, 60, 60, fx(1.0, 8, 2)},
      {"same, back face", F::kBack, 33, 35, 60, 60, fx(1.0, 8, 2)},
  };
  std::printf("| condition | markers found | wrong ids | dot error RMS | dot error max |\n");
  std::printf("|---|---:|---:|---:|---:|\n");
  for (const auto& c : conditions) {
    Score total;
    for (std::uint32_t seed = 1; seed <= 5; ++seed) {
      const Score s = measure(c, layout, seed);
      total.expected += s.expected, total.found += s.found, total.wrong += s.wrong;
      total.dots += s.dots, total.sq += s.sq, total.max = std::max(total.max, s.max);
    }
    std::printf("| %s | %d of %d | %d | %.3f px | %.3f px |\n", c.name.c_str(), total.found,
                total.expected, total.wrong, total.dots ? std::sqrt(total.sq / total.dots) : 0.0,
                total.max);
  }
}
