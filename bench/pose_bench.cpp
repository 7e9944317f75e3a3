// Speed of 3D estimation (papertrack::estimation, docs/estimation.md) on the case: five
// cameras, the 30 markers of the standard sheet, each seen by 2-3 cameras with 7-19 dots. Pixels
// are the default rig's exact projections of a flat sheet's ground truth plus 0.2 px of noise.

#include <benchmark/benchmark.h>

#include <map>

#include "papertrack/estimation/latest_observations.hpp"
#include "papertrack/estimation/planar_pose.hpp"
#include "papertrack/estimation/pose_estimator.hpp"
#include "papertrack/estimation/triangulation.hpp"
#include "support/pose_truth.hpp"

namespace {

using namespace papertrack;
using namespace papertrack::estimation;

// Observations of the flat sheet, at most `max_views` cameras per marker (the first in index
// order).
std::vector<MarkerObservation> scene_observations(std::size_t max_views) {
  const testing::TruthScene scene = testing::truth_scene("flat", 1);
  testing::ObservationOptions o;
  o.noise_px = 0.2;
  std::map<int, std::size_t> views;
  std::vector<MarkerObservation> out;
  for (MarkerObservation& m : testing::observations_from_truth(scene.truth, o)) {
    if (views[m.marker_id]++ < max_views) out.push_back(std::move(m));
  }
  return out;
}

void set_counters(benchmark::State& state, std::span<const MarkerObservation> obs) {
  std::size_t dots = 0;
  std::map<int, int> markers;
  for (const MarkerObservation& m : obs) {
    dots += m.dots.size();
    ++markers[m.marker_id];
  }
  state.counters["markers"] = static_cast<double>(markers.size());
  state.counters["views"] = static_cast<double>(obs.size());
  state.counters["dots"] = static_cast<double>(dots);
}

// The whole estimate: every marker's pose from its views. Arg 0: max views per marker.
void run_estimate(benchmark::State& state, const EstimatorOptions& options) {
  const std::vector<MarkerObservation> obs =
      scene_observations(static_cast<std::size_t>(state.range(0)));
  PoseEstimator estimator(testing::default_cameras(), options);
  for (auto _ : state) {
    const std::span<const MarkerPose> poses = estimator.estimate(obs);
    benchmark::DoNotOptimize(poses.data());
  }
  set_counters(state, obs);
  state.counters["multi_view"] = estimator.last_stats().multi_view;
}

void BM_Estimate(benchmark::State& state) {
  run_estimate(state, {});
}

void BM_EstimateAbsoluteOrientationOnly(benchmark::State& state) {
  EstimatorOptions options;
  options.multi_view_refine.method = RefineMethod::kNone;
  run_estimate(state, options);
}

void BM_EstimateCeres(benchmark::State& state) {
  EstimatorOptions options;
  options.multi_view_refine.method = RefineMethod::kCeres;
  run_estimate(state, options);
}

// Every marker from one camera's view only: the single-view fallback for all 30. Arg 0: refine
// method.
void BM_SingleViewAll(benchmark::State& state) {
  std::vector<MarkerObservation> obs = scene_observations(5);
  std::erase_if(obs, [](const MarkerObservation& m) { return m.camera_index != 0; });
  EstimatorOptions options;
  options.single_view.refine.method = static_cast<RefineMethod>(state.range(0));
  PoseEstimator estimator(testing::default_cameras(), options);
  for (auto _ : state) {
    const std::span<const MarkerPose> poses = estimator.estimate(obs);
    benchmark::DoNotOptimize(poses.data());
  }
  state.SetLabel(std::string(to_string(options.single_view.refine.method)));
  set_counters(state, obs);
}

// One marker, one view, through the public single-view function (undistortion included).
void BM_ViewPose(benchmark::State& state) {
  const std::vector<MarkerObservation> obs = scene_observations(1);
  PlanarPoseOptions options;
  options.refine.method = static_cast<RefineMethod>(state.range(0));
  std::size_t k = 0;
  for (auto _ : state) {
    const MarkerObservation& m = obs[k++ % obs.size()];
    ViewPose pose = estimate_view_pose(testing::default_cameras()[m.camera_index], m, options);
    benchmark::DoNotOptimize(pose);
  }
  state.SetLabel(std::string(to_string(options.refine.method)));
}

// One dot from all the cameras that see it, through the public function.
void BM_TriangulateDot(benchmark::State& state) {
  const std::vector<MarkerObservation> obs = scene_observations(3);
  std::map<std::pair<int, int>, std::vector<CameraPixel>> dots;
  for (const MarkerObservation& m : obs) {
    for (const DotObservation& d : m.dots) {
      dots[{m.marker_id, dot_key(d.bar, d.index)}].push_back({m.camera_index, d.pixel_px});
    }
  }
  std::vector<std::vector<CameraPixel>> seen;
  for (auto& [key, views] : dots) {
    if (views.size() >= 2) seen.push_back(views);
  }
  std::size_t k = 0;
  for (auto _ : state) {
    auto point = triangulate(testing::default_cameras(), seen[k++ % seen.size()]);
    benchmark::DoNotOptimize(point);
  }
}

// Asynchronous fusion bookkeeping: one camera delivers, the fresh set is gathered.
void BM_LatestObservationsUpdate(benchmark::State& state) {
  const std::vector<MarkerObservation> obs = scene_observations(3);
  std::vector<std::vector<MarkerObservation>> per_camera(testing::default_cameras().size());
  for (const MarkerObservation& m : obs)
    per_camera[m.camera_index].push_back(m);
  LatestObservations latest(per_camera.size(), 0.1);
  double t_s = 0;
  std::size_t c = 0;
  for (auto _ : state) {
    t_s += 0.013;
    latest.update(c, t_s, per_camera[c]);
    c = (c + 1) % per_camera.size();
    benchmark::DoNotOptimize(latest.fresh().data());
  }
}

}  // namespace

BENCHMARK(BM_Estimate)->Arg(3)->Arg(5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EstimateAbsoluteOrientationOnly)->Arg(3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EstimateCeres)->Arg(3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SingleViewAll)
    ->Arg(static_cast<int>(RefineMethod::kNone))
    ->Arg(static_cast<int>(RefineMethod::kGaussNewton))
    ->Arg(static_cast<int>(RefineMethod::kCeres))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ViewPose)
    ->Arg(static_cast<int>(RefineMethod::kNone))
    ->Arg(static_cast<int>(RefineMethod::kGaussNewton))
    ->Arg(static_cast<int>(RefineMethod::kCeres))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TriangulateDot)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LatestObservationsUpdate)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
