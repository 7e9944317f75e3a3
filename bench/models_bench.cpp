// The paper models' update for 30 markers seen by the default rig's 5 cameras (targets:
// soft-max <= 0.2 ms, physics with 10 substeps <= 2.5 ms), and the whole tracker step (estimation
// + model) per camera delivery. docs/models.md has the figures.
#include <benchmark/benchmark.h>

#include "papertrack/models/physics_model.hpp"
#include "papertrack/models/softmax_model.hpp"
#include "papertrack/tracking/tracker.hpp"
#include "support/dot_rays.hpp"

namespace {
using namespace papertrack;

const testing::ModelFrame& frame() {
  static const testing::ModelFrame f =
      testing::model_frame(testing::truth_scene("s_bend", 1), 0.2, 1);
  return f;
}

void BM_SoftMaxUpdate(benchmark::State& state) {
  models::SoftMaxModel model(testing::standard_layout());
  const models::ModelInput input = frame().input();
  for (auto _ : state)
    benchmark::DoNotOptimize(model.update(input).surface.nodes_m.data());
  state.counters["markers"] = static_cast<double>(frame().poses.size());
}
BENCHMARK(BM_SoftMaxUpdate)->Unit(benchmark::kMicrosecond);

void physics(benchmark::State& state, models::PhysicsOptions options) {
  models::PhysicsModel model(testing::standard_layout(), options);
  const models::ModelInput input = frame().input();
  model.update(input);  // the first update also places the sheet
  for (auto _ : state)
    benchmark::DoNotOptimize(model.update(input).surface.nodes_m.data());
  state.counters["markers"] = static_cast<double>(frame().poses.size());
}
void BM_PhysicsUpdate(benchmark::State& state) {
  physics(state, {});
}
void BM_PhysicsUpdateCentres(benchmark::State& state) {
  physics(state, {.control = models::ControlPoints::kMarkerCentres});
}
void BM_PhysicsUpdateGravity(benchmark::State& state) {
  physics(state, {.gravity_m_s2 = 9.81});
}
void BM_PhysicsUpdatePiterations(benchmark::State& state) {
  physics(state, {.position_iterations = static_cast<int>(state.range(0))});
}
BENCHMARK(BM_PhysicsUpdate)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PhysicsUpdateCentres)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PhysicsUpdateGravity)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PhysicsUpdatePiterations)->Arg(1)->Arg(4)->Arg(10)->Unit(benchmark::kMillisecond);

/// One delivery per iteration, cameras in turn: estimation of all 5 fresh cameras plus the model.
void tracker(benchmark::State& state, models::ModelKind kind) {
  tracking::TrackerOptions options;
  options.model = kind;
  options.max_data_age_s = 1e9;
  tracking::PaperTracker tracker(testing::default_cameras(), testing::standard_layout(), options);
  std::vector<std::vector<estimation::MarkerPixels>> per_camera;
  for (std::size_t c = 0; c < testing::default_cameras().size(); ++c)
    per_camera.push_back(testing::pixels_of(frame().observations, c));
  double t = 0;
  std::size_t c = 0;
  for (std::size_t i = 0; i < per_camera.size(); ++i)
    tracker.deliver(i, t += 0.01, per_camera[i]);
  double model_s = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tracker.deliver(c, t += 0.01, per_camera[c]).surface.nodes_m.data());
    model_s += tracker.last_timing().model_s;
    c = (c + 1) % per_camera.size();
  }
  state.counters["model_ms"] =
      benchmark::Counter(model_s * 1e3 / static_cast<double>(state.iterations()));
}
void BM_TrackerDeliverSoftMax(benchmark::State& state) {
  tracker(state, models::ModelKind::kSoftMax);
}
void BM_TrackerDeliverPhysics(benchmark::State& state) {
  tracker(state, models::ModelKind::kPhysics);
}
BENCHMARK(BM_TrackerDeliverSoftMax)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrackerDeliverPhysics)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
