// Speed of the isometric paper model (docs/isometric.md) on the case: five cameras, the 30
// markers of the standard sheet, every dot of every camera that sees a marker whole as a ray
// (~1300 rays from ~110 marker views), exact projections of the world's ground truth plus 0.2 px
// of noise. Warm: repeated updates on the same frame after the first (each starts from the last
// solution). Cold: the first update of a fresh model (soft-max start, up to cold_iterations, then
// the settling passes). Every benchmark reports the per-update median and p99 of wall and thread
// CPU time as counters (issue 14's target: 3 ms p50, 5 ms p99).
//
// BM_IsometricSolverRatio runs the Gauss-Newton with the block-sparse Cholesky (the default) and
// with the scalar SimplicialLDLT it replaced (the solver before issue 14) on the same frame,
// alternating update by update so that both see the same load, and reports both and their ratio.

#include <benchmark/benchmark.h>

#include <chrono>

#include "../tests/support/dot_rays.hpp"
#include "papertrack/models/isometric_model.hpp"
#include "papertrack/stats/cpu_time.hpp"
#include "papertrack/stats/percentile.hpp"

namespace {

using namespace papertrack;
using namespace papertrack::models;
using Clock = std::chrono::steady_clock;

const testing::ModelFrame& frame(const char* scenario) {
  static const testing::ModelFrame flat =
      testing::model_frame(testing::truth_scene("flat", 1), 0.2, 1);
  static const testing::ModelFrame cylinder =
      testing::model_frame(testing::truth_scene("cylinder", 1), 0.2, 1);
  static const testing::ModelFrame s_bend =
      testing::model_frame(testing::truth_scene("s_bend", 1), 0.2, 1);
  const std::string_view name(scenario);
  return name == "flat" ? flat : name == "s_bend" ? s_bend : cylinder;
}

// Arg 0: 0 own Gauss-Newton with the block-sparse Cholesky, 1 the same with the scalar
// SimplicialLDLT (before issue 14), 2 Ceres; arg 1: solve quads per marker.
IsometricOptions options_of(const benchmark::State& state) {
  IsometricOptions o;
  o.solver = state.range(0) == 2 ? IsometricSolver::kCeres : IsometricSolver::kGaussNewton;
  o.linear_solver = state.range(0) == 1 ? IsometricLinearSolver::kSimplicialLdlt
                                        : IsometricLinearSolver::kBlockCholesky;
  o.solve_quads_per_marker = static_cast<int>(state.range(1));
  return o;
}

std::string solver_name(const IsometricOptions& o) {
  if (o.solver == IsometricSolver::kCeres) return "ceres";
  return o.linear_solver == IsometricLinearSolver::kBlockCholesky ? "gn_block_cholesky"
                                                                  : "gn_simplicial_ldlt";
}

// Wall and thread CPU time of each timed update.
struct Samples {
  std::vector<double> wall_s, cpu_s;

  template <class F>
  void time(F&& f) {
    const double cpu0 = stats::thread_cpu_s();
    const Clock::time_point t0 = Clock::now();
    f();
    wall_s.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    cpu_s.push_back(stats::thread_cpu_s() - cpu0);
  }
  double p(bool cpu, double q) const { return stats::percentile(cpu ? cpu_s : wall_s, q) * 1e3; }
  void report(benchmark::State& state, const std::string& prefix) const {
    state.counters[prefix + "cpu_p50_ms"] = p(true, 0.5);
    state.counters[prefix + "cpu_p99_ms"] = p(true, 0.99);
    state.counters[prefix + "wall_p50_ms"] = p(false, 0.5);
    state.counters[prefix + "wall_p99_ms"] = p(false, 0.99);
  }
};

void label(benchmark::State& state, const IsometricModel& model, const testing::ModelFrame& f) {
  state.SetLabel(solver_name(model.options()) + " q" +
                 std::to_string(model.options().solve_quads_per_marker));
  state.counters["rays"] = static_cast<double>(f.rays.size());
  state.counters["iterations"] = model.last_solve().iterations;
  state.counters["err_mm"] =
      testing::surface_rms_error_m(model.state().surface, f.scene.state) * 1e3;
}

void BM_IsometricWarmUpdate(benchmark::State& state, const char* scenario) {
  const testing::ModelFrame& f = frame(scenario);
  IsometricModel model(testing::standard_layout(), options_of(state));
  model.update(f.input());
  Samples samples;
  for (auto _ : state) {
    samples.time([&] {
      const PaperState& s = model.update(f.input());
      benchmark::DoNotOptimize(s.surface.nodes_m.data());
    });
  }
  samples.report(state, "");
  label(state, model, f);
}

void BM_IsometricColdUpdate(benchmark::State& state, const char* scenario) {
  const testing::ModelFrame& f = frame(scenario);
  IsometricModel model(testing::standard_layout(), options_of(state));
  Samples samples;
  for (auto _ : state) {
    model.reset();
    samples.time([&] {
      const PaperState& s = model.update(f.input());
      benchmark::DoNotOptimize(s.surface.nodes_m.data());
    });
  }
  samples.report(state, "");
  label(state, model, f);
}

void solver_args(benchmark::internal::Benchmark* b) {
  for (int solver : {0, 1, 2})
    for (int q : {2, 3, 4})
      b->Args({solver, q});
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK_CAPTURE(BM_IsometricWarmUpdate, flat, "flat")->Apply(solver_args);
BENCHMARK_CAPTURE(BM_IsometricWarmUpdate, cylinder, "cylinder")->Apply(solver_args);
BENCHMARK_CAPTURE(BM_IsometricColdUpdate, cylinder, "cylinder")->Apply(solver_args);

// Arg 0: 1 cold updates (reset before each), 0 warm. The default 2 x 2 solve mesh. Counters:
// new_* (block-sparse Cholesky), old_* (SimplicialLDLT), ratio_* = old / new.
void BM_IsometricSolverRatio(benchmark::State& state, const char* scenario) {
  const testing::ModelFrame& f = frame(scenario);
  const bool cold = state.range(0) == 1;
  IsometricOptions old_options;
  old_options.linear_solver = IsometricLinearSolver::kSimplicialLdlt;
  IsometricModel fast(testing::standard_layout());
  IsometricModel old(testing::standard_layout(), old_options);
  fast.update(f.input());
  old.update(f.input());
  Samples fast_samples, old_samples;
  for (auto _ : state) {
    for (auto [model, samples] : {std::pair{&fast, &fast_samples}, std::pair{&old, &old_samples}}) {
      if (cold) model->reset();
      samples->time([&] {
        const PaperState& s = model->update(f.input());
        benchmark::DoNotOptimize(s.surface.nodes_m.data());
      });
    }
  }
  fast_samples.report(state, "new_");
  old_samples.report(state, "old_");
  state.counters["ratio_cpu_p50"] = old_samples.p(true, 0.5) / fast_samples.p(true, 0.5);
  state.counters["ratio_cpu_p99"] = old_samples.p(true, 0.99) / fast_samples.p(true, 0.99);
  state.counters["ratio_wall_p50"] = old_samples.p(false, 0.5) / fast_samples.p(false, 0.5);
  state.counters["ratio_wall_p99"] = old_samples.p(false, 0.99) / fast_samples.p(false, 0.99);
  state.counters["iterations_new"] = fast.last_solve().iterations;
  state.counters["iterations_old"] = old.last_solve().iterations;
  // Both solve the same equations: the same solution up to rounding.
  double worst_m = 0.0;
  for (std::size_t i = 0; i < fast.state().surface.nodes_m.size(); ++i)
    worst_m = std::max(worst_m,
                       (fast.state().surface.nodes_m[i] - old.state().surface.nodes_m[i]).norm());
  state.counters["max_diff_um"] = worst_m * 1e6;
  state.SetLabel(cold ? "cold" : "warm");
}

// Fixed counts, so that the p99 rests on 10 (warm) and 3 (cold) samples above it.
void warm_args(benchmark::internal::Benchmark* b) {
  b->Arg(0)->Iterations(1000)->Unit(benchmark::kMillisecond);
}
void cold_args(benchmark::internal::Benchmark* b) {
  b->Arg(1)->Iterations(300)->Unit(benchmark::kMillisecond);
}
BENCHMARK_CAPTURE(BM_IsometricSolverRatio, flat, "flat")->Apply(warm_args);
BENCHMARK_CAPTURE(BM_IsometricSolverRatio, cylinder, "cylinder")->Apply(warm_args);
BENCHMARK_CAPTURE(BM_IsometricSolverRatio, s_bend, "s_bend")->Apply(warm_args);
BENCHMARK_CAPTURE(BM_IsometricSolverRatio, flat, "flat")->Apply(cold_args);
BENCHMARK_CAPTURE(BM_IsometricSolverRatio, cylinder, "cylinder")->Apply(cold_args);
BENCHMARK_CAPTURE(BM_IsometricSolverRatio, s_bend, "s_bend")->Apply(cold_args);

}  // namespace

BENCHMARK_MAIN();
