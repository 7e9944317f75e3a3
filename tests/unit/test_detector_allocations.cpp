// "No allocation per frame after warm-up": global operator new is counted in this test binary.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/image_effects.hpp"
#include "papertrack/sim/planar_render.hpp"
#include "papertrack/sim/planar_view.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "support/detection_checks.hpp"

// AddressSanitizer brings its own operator new and delete; counting is done in the other builds.
#if !defined(__SANITIZE_ADDRESS__)
#define PAPERTRACK_COUNT_ALLOCATIONS 1
#endif

namespace {
std::atomic<long> allocations{0};
}  // namespace

#if PAPERTRACK_COUNT_ALLOCATIONS
void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#endif

namespace papertrack {
namespace {

cv::Mat frame(double in_plane_deg, double tilt_deg, std::uint32_t seed) {
  static const markers::SheetLayout layout = markers::SheetLayout::make({});
  const sim::PinholeCamera camera;
  sim::SheetView view;
  view.in_plane_deg = in_plane_deg;
  view.tilt_deg = tilt_deg;
  view = sim::with_min_marker_height(camera, view, layout, 60);
  cv::Mat f = sim::render_planar_f32(sim::pattern_of(layout), view.face,
                                     sim::homography_for_view(camera, view, layout.spec()));
  sim::ImageEffects effects;
  effects.noise_sigma_grey = 3;
  effects.noise_seed = seed;
  sim::apply_effects(f, effects);
  return sim::to_grey8(f);
}

TEST(MarkerDetector, DoesNotAllocatePerFrameAfterWarmUp) {
#if !PAPERTRACK_COUNT_ALLOCATIONS
  GTEST_SKIP() << "operator new belongs to AddressSanitizer in this build";
#endif
  const cv::Mat a = frame(10, 20, 1), b = frame(40, 35, 2), c = frame(75, 10, 3);
  vision::MarkerDetector detector;
  // Warm-up: every buffer grows to what frames of this size and content need.
  for (const cv::Mat* m : {&a, &b, &c})
    ASSERT_EQ(detector.detect(vision::view_of(*m)).size(), 30u);
  const long before = allocations.load();
  std::size_t found = 0;
  for (int k = 0; k < 5; ++k)
    for (const cv::Mat* m : {&a, &b, &c})
      found += detector.detect(vision::view_of(*m)).size();
  EXPECT_EQ(allocations.load() - before, 0);
  EXPECT_EQ(found, 15u * 30u);
  // Working memory stays within 4x the frame.
  EXPECT_LT(detector.working_memory_bytes(), 4u * a.total());
}

}  // namespace
}  // namespace papertrack
