// Sources that wrap a source: ReadAheadSource (its frames in order, grabbed one ahead on a thread
// of its own) and PreloadedSource (its first frames from memory, in a loop at a rate).
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "papertrack/camera/preloaded_source.hpp"
#include "papertrack/camera/read_ahead_source.hpp"

namespace papertrack::camera {
namespace {

using namespace std::chrono_literals;

/// Frames 0..count-1 of 4x3 px, each taking `grab` to produce; throws at frame `fail_at`.
class CountingSource final : public FrameSource {
 public:
  CountingSource(int count, std::chrono::milliseconds grab, int fail_at = -1)
      : count_(count), grab_(grab), fail_at_(fail_at) {}
  std::optional<Frame> next() override {
    const int k = (*calls_)++;
    std::this_thread::sleep_for(grab_);
    if (k == fail_at_) throw FrameSourceError("counting: frame " + std::to_string(k) + " broke");
    if (k >= count_) return std::nullopt;
    Frame f;
    f.grey = cv::Mat(3, 4, CV_8UC1, cv::Scalar(k));
    f.frame_number = k;
    f.capture_time_s = steady_clock_s();
    return f;
  }
  std::string describe() const override { return "counting"; }
  double nominal_rate_hz() const override { return 7.5; }
  /// Counts the next() calls begun (from the grab thread); outlives the source, which a wrapper
  /// may destroy when it is done with it.
  std::shared_ptr<const std::atomic<int>> calls() const { return calls_; }

 private:
  int count_;
  std::chrono::milliseconds grab_;
  int fail_at_;
  std::shared_ptr<std::atomic<int>> calls_ = std::make_shared<std::atomic<int>>(0);
};

bool eventually(const std::function<bool()>& condition) {
  for (auto until = std::chrono::steady_clock::now() + 5s; std::chrono::steady_clock::now() < until;
       std::this_thread::sleep_for(1ms))
    if (condition()) return true;
  return condition();
}

TEST(ReadAheadSource, EveryFrameInOrderThenTheEnd) {
  auto counting = std::make_unique<CountingSource>(20, 0ms);
  ReadAheadSource source(std::move(counting));
  for (int k = 0; k < 20; ++k) {
    const auto f = source.next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->frame_number, k);
    EXPECT_EQ(f->grey.at<std::uint8_t>(2, 3), k);
  }
  EXPECT_FALSE(source.next());
  EXPECT_FALSE(source.next());
  EXPECT_EQ(source.describe(), "counting, read ahead");
  EXPECT_EQ(source.nominal_rate_hz(), 7.5);
}

TEST(ReadAheadSource, GrabsTheNextFrameWhileTheConsumerWorksAndNoMore) {
  auto owned = std::make_unique<CountingSource>(100, 0ms);
  const auto calls = owned->calls();
  ReadAheadSource source(std::move(owned));
  // Frame 0 is grabbed without being asked for.
  ASSERT_TRUE(eventually([&] { return *calls == 1; }));
  ASSERT_EQ(source.next()->frame_number, 0);
  // Taking it starts the grab of frame 1, while "the consumer works".
  ASSERT_TRUE(eventually([&] { return *calls == 2; }));
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(*calls, 2);  // one ahead, not more
  EXPECT_EQ(source.next()->frame_number, 1);
}

TEST(ReadAheadSource, OverlapsTheGrabWithTheConsumersWork) {
  // Grab 30 ms, work 30 ms: in turn 10 frames take 600 ms, read ahead about 300.
  ReadAheadSource source(std::make_unique<CountingSource>(10, 30ms));
  const auto t0 = std::chrono::steady_clock::now();
  while (auto f = source.next())
    std::this_thread::sleep_for(30ms);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 550ms);
}

TEST(ReadAheadSource, TheSourcesErrorComesAfterTheFramesBeforeIt) {
  ReadAheadSource source(std::make_unique<CountingSource>(10, 0ms, 2));
  EXPECT_EQ(source.next()->frame_number, 0);
  EXPECT_EQ(source.next()->frame_number, 1);
  try {
    source.next();
    FAIL() << "no error";
  } catch (const FrameSourceError& e) {
    EXPECT_STREQ(e.what(), "counting: frame 2 broke");
  }
  EXPECT_FALSE(source.next());
}

TEST(ReadAheadSource, StopsWhateverItsThreadIsDoing) {
  for (const auto grab : {0ms, 100ms}) {
    const auto t0 = std::chrono::steady_clock::now();
    {
      // Blocked waiting for the consumer (0 ms), or inside a grab (100 ms).
      ReadAheadSource source(std::make_unique<CountingSource>(1000, grab));
      std::this_thread::sleep_for(20ms);
    }
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  }
}

TEST(ReadAheadSource, GrabThreadRunsAtTheRaisedNiceness) {
  errno = 0;
  const int own = getpriority(PRIO_PROCESS, static_cast<id_t>(gettid()));
  ASSERT_EQ(errno, 0);
  ReadAheadSource source(std::make_unique<CountingSource>(5, 0ms), {.nice_increment = 5});
  ASSERT_TRUE(eventually([&] { return source.grab_thread_nice().has_value(); }));
  EXPECT_EQ(*source.grab_thread_nice(), std::min(own + 5, 19));
  // The consumer's thread keeps its own.
  EXPECT_EQ(getpriority(PRIO_PROCESS, static_cast<id_t>(gettid())), own);
  EXPECT_NE(source.describe().find("at nice +5"), std::string::npos);
}

TEST(ReadAheadSource, RefusesWhatCannotRun) {
  EXPECT_THROW(ReadAheadSource(nullptr), std::invalid_argument);
  EXPECT_THROW(ReadAheadSource(std::make_unique<CountingSource>(1, 0ms), {.nice_increment = -1}),
               std::invalid_argument);
  EXPECT_THROW(ReadAheadSource(std::make_unique<CountingSource>(1, 0ms), {.nice_increment = 20}),
               std::invalid_argument);
}

TEST(PreloadedSource, PlaysTheFirstFramesBackAndForthAtItsRate) {
  auto owned = std::make_unique<CountingSource>(100, 0ms);
  const auto calls = owned->calls();
  PreloadedSource source(std::move(owned), 3, 50.0);
  EXPECT_EQ(*calls, 3);  // read once, at construction
  EXPECT_EQ(source.frame_count(), 3u);
  EXPECT_EQ(source.nominal_rate_hz(), 50.0);
  EXPECT_EQ(source.describe(), "counting, preloaded 3 frames, played back and forth at 50 Hz");
  const double t0 = steady_clock_s();
  const int held[] = {0, 1, 2, 1, 0, 1, 2, 1};  // never a jump from the last back to the first
  for (int k = 0; k < 8; ++k) {
    const double before_s = steady_clock_s();
    const auto f = source.next();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->frame_number, k);  // counts on through the turns
    EXPECT_EQ(f->grey.at<std::uint8_t>(0, 0), held[k]);
    EXPECT_GE(f->capture_time_s, before_s);  // stamped at delivery
  }
  EXPECT_EQ(*calls, 3);
  // Frame 7 is due 7 periods (140 ms) after the first.
  EXPECT_GE(steady_clock_s() - t0, 7 / 50.0 - 1e-3);
}

TEST(PreloadedSource, ShortSourcesAndBadSettings) {
  // Fewer frames than asked: what there is; a single frame over and over.
  EXPECT_EQ(PreloadedSource(std::make_unique<CountingSource>(2, 0ms), 10, 30.0).frame_count(), 2u);
  PreloadedSource one(std::make_unique<CountingSource>(1, 0ms), 5, 1000.0);
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(one.next()->grey.at<std::uint8_t>(0, 0), 0);
  EXPECT_THROW(PreloadedSource(std::make_unique<CountingSource>(0, 0ms), 10, 30.0),
               FrameSourceError);
  EXPECT_THROW(PreloadedSource(std::make_unique<CountingSource>(5, 0ms, 1), 10, 30.0),
               FrameSourceError);  // the source's own error
  EXPECT_THROW(PreloadedSource(nullptr, 1, 30.0), std::invalid_argument);
  EXPECT_THROW(PreloadedSource(std::make_unique<CountingSource>(5, 0ms), 0, 30.0),
               std::invalid_argument);
  EXPECT_THROW(PreloadedSource(std::make_unique<CountingSource>(5, 0ms), 1, 0.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace papertrack::camera
