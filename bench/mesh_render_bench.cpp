// Speed of the synthetic world's renderer (sim::MeshRenderer, docs/renderer.md): one 1280 x 960
// frame of a default-rig camera for the world's scenarios (seed 1), with the effects the
// detector is tested under (blur 0.7 px, noise 2 grey levels, an illumination gradient 1.5).
// The target is <= 15 ms per frame on one core. The argument is the camera of the default rig
// (0 looks straight down, 1-4 are tilted by 20 degrees).
//
//   build/bench/mesh_render_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <memory>
#include <string>

#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/synthetic_camera.hpp"

namespace {

using namespace papertrack;

struct Setup {
  markers::SheetLayout layout = markers::SheetLayout::make({});
  geometry::CameraRig rig = geometry::make_default_rig();
  sim::FrameEffects effects;
  std::map<std::string, sim::WorldState> worlds;
  Setup() {
    effects.blur_sigma_px = 0.7;
    effects.noise_sigma_grey = 2.0;
    effects.illumination = {1.5, 30.0};
    sim::ScenarioOptions bare, hands;
    hands.with_hands = true;
    worlds["flat"] = sim::make_scenario("flat", 1, bare)->at(0);
    worlds["cylinder"] = sim::make_scenario("cylinder", 1, bare)->at(0);
    worlds["corner_curl"] = sim::make_scenario("corner_curl", 1, bare)->at(0);
    worlds["crease"] = sim::make_scenario("crease", 1, bare)->at(0);
    worlds["flat+hand"] = sim::make_scenario("flat", 1, hands)->at(0);
    worlds["cylinder+2 hands"] = sim::make_scenario("cylinder", 1, hands)->at(0);
    worlds["pickup+hand"] = sim::make_scenario("pickup", 1, hands)->at(3.0);
  }
};
const Setup& setup() {
  static const Setup s;
  return s;
}

void render_loop(benchmark::State& state, const std::string& world_name,
                 sim::FrameEffects effects) {
  const Setup& s = setup();
  const sim::WorldState& world = s.worlds.at(world_name);
  const auto& camera = s.rig[static_cast<std::size_t>(state.range(0))];
  sim::MeshRenderer renderer(s.layout);
  renderer.render(world, camera, effects, 1);  // builds the camera's ray table
  std::uint32_t seed = 0;
  for (auto _ : state) {
    cv::Mat frame = renderer.render(world, camera, effects, ++seed);
    benchmark::DoNotOptimize(frame.data);
  }
  const sim::RenderStats& stats = renderer.last_stats();
  state.counters["triangles"] = stats.triangles_drawn;
  state.counters["capsules"] = stats.capsules_drawn;
  state.counters["edge_px"] = stats.edge_pixels;
  state.counters["scene_kpx"] = stats.scene_box.area() / 1000.0;
}

void BM_Flat(benchmark::State& state) {
  render_loop(state, "flat", setup().effects);
}
void BM_Cylinder(benchmark::State& state) {
  render_loop(state, "cylinder", setup().effects);
}
void BM_CornerCurl(benchmark::State& state) {
  render_loop(state, "corner_curl", setup().effects);
}
void BM_Crease(benchmark::State& state) {
  render_loop(state, "crease", setup().effects);
}
void BM_FlatHand(benchmark::State& state) {
  render_loop(state, "flat+hand", setup().effects);
}
void BM_CylinderTwoHands(benchmark::State& state) {
  render_loop(state, "cylinder+2 hands", setup().effects);
}
void BM_PickupHand(benchmark::State& state) {
  render_loop(state, "pickup+hand", setup().effects);
}
void BM_FlatMotionBlur(benchmark::State& state) {
  sim::FrameEffects effects = setup().effects;
  effects.motion_blur_px = {6.0, 2.0};
  render_loop(state, "flat", effects);
}
// One exposure (issue 15) of the pick-up at its fastest moment (the sheet's nodes moving most in
// 10 ms), the camera's default optics (10 ms, f/2, focused on the table): plan_exposure and
// render_exposure (arg 1) against the instant in focus (arg 0), camera 2.
void BM_PickupExposure(benchmark::State& state) {
  const Setup& s = setup();
  sim::ScenarioOptions hands;
  hands.with_hands = true;
  const std::shared_ptr<const sim::Scenario> pickup = sim::make_scenario("pickup", 1, hands);
  double fastest_t = 0, fastest = -1;
  for (double t = 0.05; t < pickup->duration_s() - 0.05; t += 0.05) {
    const sim::WorldState a = pickup->at(t - 0.005), b = pickup->at(t + 0.005);
    double most = 0;
    for (std::size_t i = 0; i < a.sheet.nodes_m.size(); ++i)
      most = std::max(most, (b.sheet.nodes_m[i] - a.sheet.nodes_m[i]).norm());
    if (most > fastest) fastest = most, fastest_t = t;
  }
  const auto& camera = s.rig[2];
  const sim::WorldFeed feed = [&](double t) -> std::optional<sim::WorldState> {
    return pickup->at(t);
  };
  const sim::WorldState middle = pickup->at(fastest_t);
  sim::MeshRenderer renderer(s.layout);
  renderer.render(middle, camera, s.effects, 1);
  std::uint32_t seed = 0;
  sim::Exposure exposure;
  for (auto _ : state) {
    cv::Mat frame;
    if (state.range(0) == 1) {
      exposure = sim::plan_exposure(&feed, fastest_t, middle, camera, s.effects);
      frame = renderer.render_exposure(exposure.sub_frames, camera, exposure.effects, ++seed);
    } else {
      frame = renderer.render(middle, camera, s.effects, ++seed);
    }
    benchmark::DoNotOptimize(frame.data);
  }
  state.counters["t_s"] = fastest_t;
  state.counters["sheet_mm_in_10ms"] = fastest * 1000;
  state.counters["sub_frames"] = static_cast<double>(exposure.sub_frames.size());
  state.counters["defocus_px"] = exposure.effects.defocus_radius_px;
  state.counters["motion_px"] = exposure.effects.motion_blur_px.norm();
}
// What a new renderer costs before its first frame: the face textures and one camera's ray table.
void BM_Startup(benchmark::State& state) {
  const Setup& s = setup();
  const auto& camera = s.rig[static_cast<std::size_t>(state.range(0))];
  for (auto _ : state) {
    sim::MeshRenderer renderer(s.layout);
    cv::Mat frame = renderer.render(s.worlds.at("flat"), camera, s.effects, 1);
    benchmark::DoNotOptimize(frame.data);
  }
}

BENCHMARK(BM_Flat)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Cylinder)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CornerCurl)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Crease)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlatHand)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CylinderTwoHands)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PickupHand)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FlatMotionBlur)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PickupExposure)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Startup)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
