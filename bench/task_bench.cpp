// The task controller's reaction to a Paper3D arrival (within 2 ms of the arrival, docs/task.md):
// PickupController::on_paper until take_command() hands out the RobotCommand it produced, on one
// core, for the reaction that does the most (Measure: the bulge estimate, the grasp plan and the
// left hand's pre-grasp command) and for a guard-only one (Lift: is the sheet rising with the
// hand?). Per-sample p50/p99 as counters; docs/task.md has the figures.
#include <benchmark/benchmark.h>

#include <chrono>

#include "papertrack/stats/percentile.hpp"
#include "support/scripted_pickup.hpp"

namespace {
using namespace papertrack;
using Clock = std::chrono::steady_clock;

void report(benchmark::State& state, std::vector<double> samples_s) {
  state.counters["p50_us"] = stats::percentile(samples_s, 0.5) * 1e6;
  state.counters["p99_us"] = stats::percentile(std::move(samples_s), 0.99) * 1e6;
}

// A fresh controller brought to Measure per iteration (not timed); timed: the Paper3D of the
// bulge arriving, to the pre-grasp command.
void BM_PaperToCommandMeasure(benchmark::State& state) {
  std::vector<double> samples_s;
  for (auto _ : state) {
    testing::ScriptedPickup rig;
    if (!rig.run_until("bulge/measure", 20.0)) {
      state.SkipWithError("the scripted pick-up never reached measure");
      return;
    }
    rig.now += 0.05;
    const models::PaperState paper =
        testing::make_paper_state(rig.placement, rig.shape, rig.now - 0.01);
    const Clock::time_point t0 = Clock::now();
    rig.controller.on_paper(paper, rig.now);
    std::optional<robot::RobotCommand> command = rig.controller.take_command();
    const Clock::time_point t1 = Clock::now();
    benchmark::DoNotOptimize(command);
    if (!command || rig.controller.state().leaf_state != "pregrasp") {
      state.SkipWithError("the Paper3D of the bulge did not lead to the pre-grasp");
      return;
    }
    const double s = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(s);
    samples_s.push_back(s);
  }
  report(state, std::move(samples_s));
}
BENCHMARK(BM_PaperToCommandMeasure)
    ->UseManualTime()
    ->Iterations(200)
    ->Unit(benchmark::kMicrosecond);

// In Lift, every Paper3D is checked against the hand's rise; no transition, no command.
void BM_PaperInLift(benchmark::State& state) {
  testing::ScriptedPickup rig;
  if (!rig.run_until("attempt/lift", 40.0)) {
    state.SkipWithError("the scripted pick-up never reached lift");
    return;
  }
  const models::PaperState paper =
      testing::make_paper_state(rig.placement, rig.shape, rig.now - 0.01);
  std::vector<double> samples_s;
  for (auto _ : state) {
    const Clock::time_point t0 = Clock::now();
    rig.controller.on_paper(paper, rig.now);
    benchmark::DoNotOptimize(rig.controller.take_command());
    const Clock::time_point t1 = Clock::now();
    const double s = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(s);
    samples_s.push_back(s);
  }
  if (rig.controller.state().leaf_state != "lift") state.SkipWithError("left lift");
  report(state, std::move(samples_s));
}
BENCHMARK(BM_PaperInLift)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
