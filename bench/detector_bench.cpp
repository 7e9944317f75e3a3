// The marker detector against its anchors (docs/benchmarks.md), in one binary and one run:
//
//   BM_Papertrack          our MarkerDetector on a 1280x960 frame of the standard A4 sheet (30
//                          markers) in perspective; per-stage times, markers found, dot error
//                          against the ground truth, allocations per frame, working memory
//   BM_ArucoDetect         cv::aruco::detectMarkers (DICT_4X4_50, default parameters), OpenCV
//                          limited to one thread, on the same sheet with 30 ArUco markers
//   BM_ArucoDetectOpenCvThreads   the same with OpenCV's default thread pool, for reference
//   BM_AprilTag3Detect     AprilTag 3 (tag36h11, default parameters, 1 thread), 30 tags
//
// All three frames come from the same renderer (papertrack::sim, exact area anti-aliasing), the
// same homography and the same blur and noise. The view (40 degree tilt, 20 degree in-plane
// turn, whole sheet centred in the frame) makes our smallest marker 60 px tall. The tags are
// squares as wide as our markers (the largest square in a marker's footprint that keeps the
// grid's gaps), centred where our markers are, so they appear 13/17 as tall.
//
// Extra flags: --save_frames=DIR writes the three frames as PNG; --min_marker_height_px=H sizes
// the view for another smallest marker height (default 60).

#include <apriltag.h>
#include <benchmark/benchmark.h>
#include <tag36h11.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <new>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/image_effects.hpp"
#include "papertrack/sim/planar_render.hpp"
#include "papertrack/sim/planar_view.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"

// ---------------------------------------------------------------------------------------------
// Allocation counting: every global operator new of the process (our code, the standard library
// and OpenCV's C++ code; not C's malloc, so not AprilTag) bumps this counter.

namespace {
std::atomic<long long> g_new_calls{0};

void* counted_alloc(std::size_t size) {
  g_new_calls.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void* counted_aligned_alloc(std::size_t size, std::align_val_t alignment) {
  g_new_calls.fetch_add(1, std::memory_order_relaxed);
  const auto a = static_cast<std::size_t>(alignment);
  return std::aligned_alloc(a, (std::max<std::size_t>(size, 1) + a - 1) / a * a);
}
// Out of line, so that GCC does not see free() inlined next to operator new and warn of a
// mismatch (-Wmismatched-new-delete) in code that pairs new and delete correctly.
[[gnu::noinline]] void counted_free(void* p) noexcept {
  std::free(p);
}
}  // namespace

void* operator new(std::size_t size) {
  if (void* p = counted_alloc(size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  if (void* p = counted_alloc(size)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return counted_alloc(size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return counted_alloc(size);
}
void* operator new(std::size_t size, std::align_val_t a) {
  if (void* p = counted_aligned_alloc(size, a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t a) {
  if (void* p = counted_aligned_alloc(size, a)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_aligned_alloc(size, a);
}
void* operator new[](std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_aligned_alloc(size, a);
}
void operator delete(void* p) noexcept {
  counted_free(p);
}
void operator delete[](void* p) noexcept {
  counted_free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  counted_free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  counted_free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  counted_free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  counted_free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  counted_free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  counted_free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  counted_free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  counted_free(p);
}
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  counted_free(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  counted_free(p);
}

namespace {

using namespace papertrack;
using markers::Point2;

// Set once by main() from --min_marker_height_px before the scene is built.
struct BenchConfig {
  double min_marker_height_px = 60.0;  // the frame: every one of our markers >= 60 px
};
BenchConfig& config() {
  static BenchConfig c;
  return c;
}
constexpr int kMarkerCount = 30;

// ---------------------------------------------------------------------------------------------
// The three frames

struct AprilFamily {
  std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> family{tag36h11_create(),
                                                                          tag36h11_destroy};
};

struct Scene {
  markers::SheetLayout layout = markers::SheetLayout::make({});
  sim::PinholeCamera camera;
  cv::Matx33d image_H_paper;
  double tag_side_mm = 0;
  double min_marker_height_px = 0, min_tag_height_px = 0;
  std::vector<sim::PlanarMarkerTruth> truth;
  cv::Mat ours, aruco, april;  // CV_8UC1, 1280 x 960
};

// Ink cells of an n x n grid of square cells covering a square of side `side_mm` centred at
// `center_mm`; `is_black(row, col)` says which cells are printed.
template <class IsBlack>
void add_cells(sim::PaperPattern& pattern, Point2 center_mm, double side_mm, int n,
               IsBlack&& is_black) {
  const double cell = side_mm / n, x0 = center_mm.x - side_mm / 2, y0 = center_mm.y - side_mm / 2;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      if (is_black(r, c))
        pattern.rects.push_back(
            {{x0 + c * cell, y0 + r * cell, x0 + (c + 1) * cell, y0 + (r + 1) * cell}, +1});
}

double tag_height_px(const cv::Matx33d& H, Point2 c, double side_mm) {
  const Point2 top = sim::project(H, {c.x, c.y - side_mm / 2});
  const Point2 bottom = sim::project(H, {c.x, c.y + side_mm / 2});
  return std::hypot(bottom.x - top.x, bottom.y - top.y);
}

double min_tag_height_px(const Scene& s, const cv::Matx33d& H) {
  double smallest = 1e300;
  for (const auto& m : s.layout.markers())
    smallest = std::min(smallest, tag_height_px(H, m.center_mm, s.tag_side_mm));
  return smallest;
}

// The cells of tag `id`, a width_at_border x width_at_border grid inside its white ring: the
// family's bits, most significant first, at (bit_x, bit_y) from the black border's top-left
// cell, 1 = white; every other cell of the grid (the border) black.
std::vector<std::uint8_t> april_white_cells(const apriltag_family_t& f, int id) {
  const int n = f.width_at_border;
  std::vector<std::uint8_t> white(static_cast<std::size_t>(n * n), 0);
  const std::uint64_t code = f.codes[id];
  for (std::uint32_t i = 0; i < f.nbits; ++i)
    if ((code >> (f.nbits - 1 - i)) & 1u) white[f.bit_y[i] * n + f.bit_x[i]] = 1;
  return white;
}

// Our reading of the family layout must agree with the library's own tag image.
void check_against_apriltag_image(apriltag_family_t& f, int id,
                                  const std::vector<std::uint8_t>& white) {
  // libapriltag does not export image_u8_destroy; the image and its pixels come from calloc.
  const auto destroy = [](image_u8_t* p) {
    std::free(p->buf);
    std::free(p);
  };
  std::unique_ptr<image_u8_t, decltype(destroy)> im(apriltag_to_image(&f, id), destroy);
  const int n = f.width_at_border, start = (f.total_width - n) / 2;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const bool lib_white = im->buf[(start + y) * im->stride + start + x] > 127;
      if (lib_white != bool(white[y * n + x]))
        throw std::runtime_error("tag36h11 cell layout disagrees with apriltag_to_image for id " +
                                 std::to_string(id));
    }
}

Scene make_scene() {
  Scene s;
  const auto& spec = s.layout.spec();
  s.tag_side_mm = s.layout.markers().front().width_mm;  // widest square in a marker's footprint
  sim::SheetView view;
  view.in_plane_deg = 20;
  view.tilt_deg = 40;
  view.tilt_axis_deg = 75;
  // Distance: our smallest marker 60 px tall (bisection; heights fall with distance here). Then
  // centre the sheet's image in the frame by moving the pivot's image point, and repeat.
  const cv::Point2d frame_centre((s.camera.image_size.width - 1) / 2.0,
                                 (s.camera.image_size.height - 1) / 2.0);
  for (int round = 0; round < 8; ++round) {
    double near = 100, far = 5000;
    for (int i = 0; i < 100; ++i) {
      view.distance_mm = 0.5 * (near + far);
      const auto H = sim::homography_for_view(s.camera, view, spec);
      const double h = sim::min_marker_height_px(H, s.layout);
      (h >= config().min_marker_height_px ? near : far) = view.distance_mm;
    }
    view.distance_mm = near;
    const cv::Matx33d H = sim::homography_for_view(s.camera, view, spec);
    cv::Point2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const Point2 c : {Point2{0, 0}, Point2{spec.width_mm, 0},
                           Point2{spec.width_mm, spec.height_mm}, Point2{0, spec.height_mm}}) {
      const Point2 p = sim::project(H, c);
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
    }
    const Point2 pivot = view.pivot_image_px.value_or(s.camera.principal_point_px);
    view.pivot_image_px = Point2{pivot.x + frame_centre.x - (lo.x + hi.x) / 2,
                                 pivot.y + frame_centre.y - (lo.y + hi.y) / 2};
  }
  s.image_H_paper = sim::homography_for_view(s.camera, view, spec);
  s.min_marker_height_px = sim::min_marker_height_px(s.image_H_paper, s.layout);
  s.min_tag_height_px = min_tag_height_px(s, s.image_H_paper);
  if (!sim::paper_in_image(s.image_H_paper, spec, s.camera.image_size, 10.0))
    throw std::runtime_error("the benchmark view does not show the whole sheet (distance " +
                             std::to_string(view.distance_mm) + " mm)");
  s.truth = sim::ground_truth(s.layout, s.image_H_paper, s.camera.image_size);

  // Same greys, blur and noise for every frame.
  sim::PlanarRenderOptions greys;
  greys.image_size = s.camera.image_size;
  sim::ImageEffects effects;
  effects.blur_sigma_px = 0.7;
  effects.noise_sigma_grey = 2.0;
  effects.noise_seed = 2024;
  const auto finish = [&](const sim::PaperPattern& pattern) {
    cv::Mat f = sim::render_planar_f32(pattern, markers::Face::kFront, s.image_H_paper, greys);
    sim::apply_effects(f, effects);
    return sim::to_grey8(f);
  };
  s.ours = finish(sim::pattern_of(s.layout));

  const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  sim::PaperPattern aruco{spec.width_mm, spec.height_mm, {}};
  for (int id = 0; id < kMarkerCount; ++id) {
    cv::Mat bits;  // one pixel per cell: 4 x 4 data cells inside a one-cell black border
    cv::aruco::drawMarker(dictionary, id, dictionary->markerSize + 2, bits, 1);
    add_cells(aruco, s.layout.markers()[id].center_mm, s.tag_side_mm, bits.rows,
              [&](int r, int c) { return bits.at<std::uint8_t>(r, c) < 128; });
  }
  s.aruco = finish(aruco);

  AprilFamily april_family;
  apriltag_family_t& f = *april_family.family;
  if (f.reversed_border || f.total_width - f.width_at_border != 2)
    throw std::runtime_error("unexpected tag36h11 layout (reversed border or wide quiet zone)");
  sim::PaperPattern april{spec.width_mm, spec.height_mm, {}};
  for (int id = 0; id < kMarkerCount; ++id) {
    const auto white = april_white_cells(f, id);
    check_against_apriltag_image(f, id, white);
    add_cells(april, s.layout.markers()[id].center_mm, s.tag_side_mm, f.width_at_border,
              [&](int r, int c) { return !white[r * f.width_at_border + c]; });
  }
  s.april = finish(april);
  return s;
}

const Scene& scene() {
  static const Scene s = make_scene();
  return s;
}

// ---------------------------------------------------------------------------------------------
// Benchmarks

void BM_Papertrack(benchmark::State& state) {
  const Scene& s = scene();
  const auto image = vision::view_of(s.ours);
  vision::MarkerDetector detector;
  detector.detect(image);  // warm-up: buffers sized for this frame
  vision::StageTimes sum;
  const long long news_before = g_new_calls.load();
  std::size_t found = 0;
  for (auto _ : state) {
    const auto detected = detector.detect(image);
    benchmark::DoNotOptimize(detected.data());
    found = detected.size();
    const auto& t = detector.last_times();
    sum.threshold_ms += t.threshold_ms, sum.median_ms += t.median_ms,
        sum.regions_ms += t.regions_ms, sum.identify_ms += t.identify_ms,
        sum.total_ms += t.total_ms;
  }
  const long long news = g_new_calls.load() - news_before;
  using benchmark::Counter;
  state.counters["threshold_ms"] = Counter(sum.threshold_ms, Counter::kAvgIterations);
  state.counters["median_ms"] = Counter(sum.median_ms, Counter::kAvgIterations);
  state.counters["regions_ms"] = Counter(sum.regions_ms, Counter::kAvgIterations);
  state.counters["identify_ms"] = Counter(sum.identify_ms, Counter::kAvgIterations);
  state.counters["stages_total_ms"] = Counter(sum.total_ms, Counter::kAvgIterations);
  state.counters["allocs_per_frame"] = Counter(double(news), Counter::kAvgIterations);
  state.counters["markers"] = double(found);
  state.counters["working_memory_x_frame"] =
      double(detector.working_memory_bytes()) / double(s.ours.total());

  // Accuracy of the last result against the ground truth (outside the timed loop).
  std::map<int, const sim::PlanarMarkerTruth*> truth;
  for (const auto& t : s.truth)
    truth[t.id] = &t;
  double sq = 0;
  int dots = 0, correct = 0;
  for (const auto& m : detector.detect(image)) {
    const auto it = truth.find(m.id);
    if (it == truth.end()) continue;
    ++correct;
    for (const auto& d : m.dots())
      for (const auto& t : it->second->dots)
        if (t.bar == d.bar && t.index == d.index) {
          sq += std::pow(d.center_px.x - t.center_px.x, 2) +
                std::pow(d.center_px.y - t.center_px.y, 2);
          ++dots;
        }
  }
  state.counters["correct_ids"] = correct;
  state.counters["dot_rms_px"] = dots ? std::sqrt(sq / dots) : -1.0;
  state.counters["min_height_px"] = s.min_marker_height_px;
}

// Corner error of square tag detections: each corner against the nearest true corner of its id.
struct CornerScore {
  int correct = 0;
  double rms_px = -1;
  Point2 mean_px;  // mean signed error: a constant offset is a pixel-convention difference
};
CornerScore score_corners(const Scene& s, const std::vector<int>& ids,
                          const std::vector<std::array<Point2, 4>>& corners) {
  CornerScore score;
  double sq = 0;
  int n = 0;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] < 0 || ids[k] >= kMarkerCount) continue;
    ++score.correct;
    const Point2 c = s.layout.markers()[ids[k]].center_mm;
    const double h = s.tag_side_mm / 2;
    for (const Point2& p : corners[k]) {
      double best = 1e300;
      Point2 best_error;
      for (const Point2 q : {Point2{c.x - h, c.y - h}, Point2{c.x + h, c.y - h},
                             Point2{c.x + h, c.y + h}, Point2{c.x - h, c.y + h}}) {
        const Point2 t = sim::project(s.image_H_paper, q);
        const double d2 = std::pow(p.x - t.x, 2) + std::pow(p.y - t.y, 2);
        if (d2 < best) best = d2, best_error = {p.x - t.x, p.y - t.y};
      }
      sq += best, ++n;
      score.mean_px.x += best_error.x, score.mean_px.y += best_error.y;
    }
  }
  if (n) {
    score.rms_px = std::sqrt(sq / n);
    score.mean_px = {score.mean_px.x / n, score.mean_px.y / n};
  }
  return score;
}

void run_aruco(benchmark::State& state, int threads) {
  const Scene& s = scene();
  const int previous_threads = cv::getNumThreads();
  cv::setNumThreads(threads);
  const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  const auto parameters = cv::aruco::DetectorParameters::create();
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(s.aruco, dictionary, corners, ids, parameters);  // warm-up
  const long long news_before = g_new_calls.load();
  for (auto _ : state) {
    cv::aruco::detectMarkers(s.aruco, dictionary, corners, ids, parameters);
    benchmark::DoNotOptimize(ids.data());
  }
  const long long news = g_new_calls.load() - news_before;
  cv::setNumThreads(previous_threads);
  std::vector<std::array<Point2, 4>> quads;
  for (const auto& c : corners)
    quads.push_back({Point2{c[0].x, c[0].y}, Point2{c[1].x, c[1].y}, Point2{c[2].x, c[2].y},
                     Point2{c[3].x, c[3].y}});
  const CornerScore score = score_corners(s, ids, quads);
  using benchmark::Counter;
  state.counters["markers"] = double(ids.size());
  state.counters["correct_ids"] = score.correct;
  state.counters["corner_rms_px"] = score.rms_px;
  state.counters["corner_bias_x_px"] = score.mean_px.x;
  state.counters["corner_bias_y_px"] = score.mean_px.y;
  state.counters["allocs_per_frame"] = Counter(double(news), Counter::kAvgIterations);
  state.counters["min_height_px"] = s.min_tag_height_px;
}

void BM_ArucoDetect(benchmark::State& state) {
  run_aruco(state, 1);
}
void BM_ArucoDetectOpenCvThreads(benchmark::State& state) {
  run_aruco(state, -1);
}

void BM_AprilTag3Detect(benchmark::State& state) {
  const Scene& s = scene();
  AprilFamily family;
  std::unique_ptr<apriltag_detector_t, void (*)(apriltag_detector_t*)> detector(
      apriltag_detector_create(), apriltag_detector_destroy);
  apriltag_detector_add_family(detector.get(), family.family.get());
  detector->nthreads = 1;
  // image_u8_t views the frame; AprilTag does not write to its input.
  image_u8_t image{s.april.cols, s.april.rows, static_cast<std::int32_t>(s.april.step),
                   s.april.data};
  const auto detect = [&] {
    zarray_t* found = apriltag_detector_detect(detector.get(), &image);
    return std::unique_ptr<zarray_t, void (*)(zarray_t*)>(found, apriltag_detections_destroy);
  };
  detect();  // warm-up
  int count = 0;
  for (auto _ : state) {
    const auto found = detect();
    count = zarray_size(found.get());
    benchmark::DoNotOptimize(count);
  }
  const auto found = detect();
  std::vector<int> ids;
  std::vector<std::array<Point2, 4>> quads;
  for (int i = 0; i < zarray_size(found.get()); ++i) {
    apriltag_detection_t* d = nullptr;
    zarray_get(found.get(), i, &d);
    ids.push_back(d->id);
    // AprilTag puts the top-left pixel's centre at (0.5, 0.5) (here its corners sit +0.49 px
    // off the truth in x and y without this); OpenCV's convention, ours, puts it at (0, 0).
    std::array<Point2, 4> q;
    for (int k = 0; k < 4; ++k)
      q[k] = {d->p[k][0] - 0.5, d->p[k][1] - 0.5};
    quads.push_back(q);
  }
  const CornerScore score = score_corners(s, ids, quads);
  state.counters["markers"] = count;
  state.counters["correct_ids"] = score.correct;
  state.counters["corner_rms_px"] = score.rms_px;
  state.counters["corner_bias_x_px"] = score.mean_px.x;
  state.counters["corner_bias_y_px"] = score.mean_px.y;
  state.counters["min_height_px"] = s.min_tag_height_px;
}

void configure(benchmark::internal::Benchmark* b) {
  b->UseRealTime()->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);
}

BENCHMARK(BM_Papertrack)->Apply(configure);
BENCHMARK(BM_ArucoDetect)->Apply(configure);
BENCHMARK(BM_ArucoDetectOpenCvThreads)->Apply(configure);
BENCHMARK(BM_AprilTag3Detect)->Apply(configure);

}  // namespace

int main(int argc, char** argv) {
  std::string save_dir;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg.starts_with("--save_frames=")) {
      save_dir = std::string(arg.substr(std::string_view("--save_frames=").size()));
    } else if (arg.starts_with("--min_marker_height_px=")) {
      const std::string value(arg.substr(std::string_view("--min_marker_height_px=").size()));
      char* end = nullptr;
      const double h = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !(h >= 20 && h <= 200)) {
        std::fprintf(stderr, "detector_bench: --min_marker_height_px wants a number in 20..200\n");
        return 2;
      }
      config().min_marker_height_px = h;
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  try {
    const Scene& s = scene();
    std::fprintf(stderr, "frames: %dx%d, smallest marker %.1f px tall, smallest tag %.1f px tall\n",
                 s.ours.cols, s.ours.rows, s.min_marker_height_px, s.min_tag_height_px);
    if (!save_dir.empty()) {
      for (const auto& [name, image] :
           {std::pair{"papertrack", &s.ours}, std::pair{"aruco", &s.aruco},
            std::pair{"apriltag", &s.april}})
        if (!cv::imwrite(save_dir + "/" + name + ".png", *image))
          throw std::runtime_error("cannot write " + save_dir + "/" + name + ".png");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "detector_bench: %s\n", e.what());
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
