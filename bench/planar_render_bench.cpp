// Speed of the synthetic-frame renderers of papertrack::sim on the detector benchmark's kind of
// frame: the standard A4 sheet filling a 1280x960 frame in perspective (markers >= 60 px tall).

#include <benchmark/benchmark.h>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/image_effects.hpp"
#include "papertrack/sim/planar_render.hpp"
#include "papertrack/sim/planar_view.hpp"

namespace {

using namespace papertrack;

struct View {
  markers::SheetLayout layout = markers::SheetLayout::make({});
  cv::Matx33d H;
  View() {
    const sim::PinholeCamera camera;
    sim::SheetView view;
    view.in_plane_deg = 20;
    view.tilt_deg = 40;
    view.tilt_axis_deg = 15;
    view = sim::with_min_marker_height(camera, view, layout, 60);
    H = sim::homography_for_view(camera, view, layout.spec());
  }
};
const View& view() {
  static const View v;
  return v;
}

void BM_RenderPlanarExact(benchmark::State& state) {
  const auto& v = view();
  for (auto _ : state) {
    cv::Mat frame = sim::render_planar(v.layout, markers::Face::kFront, v.H);
    benchmark::DoNotOptimize(frame.data);
  }
}

void BM_RenderPlanarSupersampled(benchmark::State& state) {
  const auto& v = view();
  sim::SupersampleOptions sampling;
  sampling.samples_per_axis = static_cast<int>(state.range(0));
  for (auto _ : state) {
    cv::Mat frame =
        sim::render_planar_supersampled(v.layout, markers::Face::kFront, v.H, {}, sampling);
    benchmark::DoNotOptimize(frame.data);
  }
}

void BM_ImageEffects(benchmark::State& state) {
  const auto& v = view();
  const cv::Mat clean =
      sim::render_planar_f32(sim::pattern_of(v.layout), markers::Face::kFront, v.H);
  sim::ImageEffects effects;
  effects.illumination = {2.0, 30.0};
  effects.blur_sigma_px = 0.7;
  effects.noise_sigma_grey = 2.0;
  for (auto _ : state) {
    cv::Mat frame = clean.clone();
    sim::apply_effects(frame, effects);
    benchmark::DoNotOptimize(frame.data);
  }
}

BENCHMARK(BM_RenderPlanarExact)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderPlanarSupersampled)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ImageEffects)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
