// "No image allocated per frame after warm-up" on the capture path (services/capture: the
// synthetic camera read ahead, then the detector): every allocation of at least
// kLargeBytes, through malloc and its aligned kinds (cv::Mat's buffers come from cv::fastMalloc,
// not operator new), is counted in this test binary. A 1280 x 960 frame is 1.2 MB, above glibc's
// default mmap threshold: such an allocation per frame makes the resident memory swing by frames
// (docs/reliability.md, "Endurance and faults").
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <memory>

#include "papertrack/camera/read_ahead_source.hpp"
#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/recent_world.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"

// AddressSanitizer brings its own allocator; counting is done in the other builds.
#if !defined(__SANITIZE_ADDRESS__)
#define PAPERTRACK_COUNT_ALLOCATIONS 1
#endif

namespace {
// glibc's default M_MMAP_THRESHOLD: what it would map and unmap per call.
constexpr std::size_t kLargeBytes = 128 * 1024;
std::atomic<long> large_allocations{0};
std::atomic<long> large_bytes{0};
#if PAPERTRACK_COUNT_ALLOCATIONS
void count(std::size_t size) {
  if (size >= kLargeBytes) ++large_allocations, large_bytes += static_cast<long>(size);
}
#endif
}  // namespace

#if PAPERTRACK_COUNT_ALLOCATIONS
// glibc's own entry points, which its malloc and friends are aliases of.
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);

void* malloc(std::size_t size) {
  count(size);
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count(n * size);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count(size);
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count(size);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count(size);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count(size);
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

namespace papertrack {
namespace {

/// A scenario played over and over, as papertrack-sim run --loop feeds the live captures; the
/// world's time goes on (a live feed's states follow one another).
sim::WorldFeed looped(std::shared_ptr<const sim::Scenario> scenario) {
  return [scenario](double t_s) -> std::optional<sim::WorldState> {
    sim::WorldState world = scenario->at(std::fmod(t_s, scenario->duration_s()));
    world.time_s = t_s;
    return world;
  };
}

TEST(CaptureAllocations, LiveSyntheticFramesAndDetectionAllocateNoImagePerFrame) {
#if !PAPERTRACK_COUNT_ALLOCATIONS
  GTEST_SKIP() << "malloc belongs to AddressSanitizer in this build";
#endif
  const markers::SheetLayout layout = markers::SheetLayout::make({});
  const geometry::CameraRig rig = geometry::make_default_rig();
  const geometry::PinholeCamera& camera = rig.cameras().front();
  constexpr double kRate_hz = 15;
  int sub_frame_exposures = 0, motion_kernel_exposures = 0;
  // A sheet slid across the table (exposures of one render smeared by the motion kernel) and
  // one peeled up and lifted (of several sub-frames).
  for (const char* name : {"slide", "pickup"}) {
    SCOPED_TRACE(name);
    std::shared_ptr<const sim::Scenario> scenario = sim::make_scenario(name, 1, {});
    const int loop = static_cast<int>(std::lround(scenario->duration_s() * kRate_hz));
    sim::SyntheticCameraOptions options;
    options.rate_hz = kRate_hz;
    options.with_truth = false;  // as papertrack-capture
    // As papertrack-capture films the live world: the source read ahead on its own thread, then
    // detection.
    camera::ReadAheadSource source(std::make_unique<sim::SyntheticCameraSource>(
        looped(scenario), name, layout, camera, options));
    vision::MarkerDetector detector;
    const sim::WorldFeed feed = looped(scenario);
    sim::RecentWorld recent;  // the source's own exposures, planned again to see their kinds
    std::size_t found = 0;
    const auto run = [&](int frames, bool tally) {
      for (int f = 0; f < frames; ++f) {
        std::optional<camera::Frame> frame = source.next();
        ASSERT_TRUE(frame);
        found += detector.detect(vision::view_of(frame->grey)).size();
        const sim::Exposure e =
            sim::plan_live_exposure(recent, *feed(frame->stream_time_s), camera, options.effects);
        if (!tally) continue;
        sub_frame_exposures += e.sub_frames.size() > 1 ? 1 : 0;
        motion_kernel_exposures +=
            e.sub_frames.size() == 1 && e.effects.motion_blur_px.norm() > 1e-3 ? 1 : 0;
      }
    };
    // Warm-up: the whole scenario once (the ray table; every buffer of the renderer and the
    // detector grown to what these frames need), then past the jump back to its start.
    constexpr int kAfterTheJump = 3;
    run(loop + kAfterTheJump, false);
    const long before = large_allocations.load(), before_bytes = large_bytes.load();
    found = 0;
    const int counted = loop - kAfterTheJump;
    run(counted, true);
    EXPECT_EQ(large_allocations.load() - before, 0)
        << (large_bytes.load() - before_bytes) / counted << " bytes per frame";
    EXPECT_GT(found, static_cast<std::size_t>(counted) * 5) << "the frames must show the sheet";
  }
  // Both ways of rendering a moving sheet were among the frames counted.
  EXPECT_GT(sub_frame_exposures, 0);
  EXPECT_GT(motion_kernel_exposures, 0);
}

}  // namespace
}  // namespace papertrack
