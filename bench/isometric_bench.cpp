// Speed of the isometric paper model (docs/isometric.md) on the case: five cameras, the 30
// markers of the standard sheet, every dot of every camera that sees a marker whole as a ray
// (~1300 rays from ~110 marker views), exact projections of the world's ground truth plus 0.2 px
// of noise. Warm: repeated updates on the same frame after the first (each starts from the last
// solution). Cold: the first update of a fresh model (soft-max start, up to cold_iterations).

#include <benchmark/benchmark.h>

#include "../tests/support/dot_rays.hpp"
#include "papertrack/models/isometric_model.hpp"

namespace {

using namespace papertrack;
using namespace papertrack::models;

const testing::ModelFrame& frame(const char* scenario) {
  static const testing::ModelFrame flat =
      testing::model_frame(testing::truth_scene("flat", 1), 0.2, 1);
  static const testing::ModelFrame cylinder =
      testing::model_frame(testing::truth_scene("cylinder", 1), 0.2, 1);
  return std::string_view(scenario) == "flat" ? flat : cylinder;
}

IsometricOptions options_of(const benchmark::State& state) {
  IsometricOptions o;
  o.solver = state.range(0) == 0 ? IsometricSolver::kGaussNewton : IsometricSolver::kCeres;
  o.solve_quads_per_marker = static_cast<int>(state.range(1));
  return o;
}

void label(benchmark::State& state, const IsometricModel& model, const testing::ModelFrame& f) {
  state.SetLabel(
      std::string(model.options().solver == IsometricSolver::kCeres ? "ceres" : "gauss_newton") +
      " q" + std::to_string(model.options().solve_quads_per_marker));
  state.counters["rays"] = static_cast<double>(f.rays.size());
  state.counters["iterations"] = model.last_solve().iterations;
  state.counters["err_mm"] =
      testing::surface_rms_error_m(model.state().surface, f.scene.state) * 1e3;
}

// Arg 0: solver (0 own Gauss-Newton, 1 Ceres); arg 1: solve quads per marker.
void BM_IsometricWarmUpdate(benchmark::State& state, const char* scenario) {
  const testing::ModelFrame& f = frame(scenario);
  IsometricModel model(testing::standard_layout(), options_of(state));
  model.update(f.input());
  for (auto _ : state) {
    const PaperState& s = model.update(f.input());
    benchmark::DoNotOptimize(s.surface.nodes_m.data());
  }
  label(state, model, f);
}

void BM_IsometricColdUpdate(benchmark::State& state, const char* scenario) {
  const testing::ModelFrame& f = frame(scenario);
  IsometricModel model(testing::standard_layout(), options_of(state));
  for (auto _ : state) {
    model.reset();
    const PaperState& s = model.update(f.input());
    benchmark::DoNotOptimize(s.surface.nodes_m.data());
  }
  label(state, model, f);
}

void solver_args(benchmark::internal::Benchmark* b) {
  for (int solver : {0, 1})
    for (int q : {2, 3, 4})
      b->Args({solver, q});
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK_CAPTURE(BM_IsometricWarmUpdate, flat, "flat")->Apply(solver_args);
BENCHMARK_CAPTURE(BM_IsometricWarmUpdate, cylinder, "cylinder")->Apply(solver_args);
BENCHMARK_CAPTURE(BM_IsometricColdUpdate, cylinder, "cylinder")->Apply(solver_args);

}  // namespace

BENCHMARK_MAIN();
