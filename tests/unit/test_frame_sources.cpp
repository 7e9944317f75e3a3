// Camera sources (docs/sim.md, "Camera sources"): image folders and globs, video files, V4L2
// devices and their errors, pacing, and the synthetic camera of the simulated world.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>
#include <utility>

#include "papertrack/camera/frame_source.hpp"
#include "papertrack/camera/image_folder_source.hpp"
#include "papertrack/camera/make_frame_source.hpp"
#include "papertrack/camera/pacing.hpp"
#include "papertrack/camera/video_capture_source.hpp"
#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "support/run_program.hpp"

namespace papertrack {
namespace {

namespace fs = std::filesystem;
using camera::FrameSourceError;

// A frame whose pixels say which frame it is: level 20 + 30 k, with a gradient so that a
// conversion that mixes channels wrongly shows.
cv::Mat numbered_grey(int k, cv::Size size = {64, 48}) {
  cv::Mat m(size, CV_8UC1);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      m.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(20 + 30 * k + x / 8);
  return m;
}

// The error a call throws, or "" when it does not throw.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const FrameSourceError& e) {
    return e.what();
  }
  return "";
}

class FrameSources : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = testing::scratch_dir(std::string("frames_") + info->name());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path folder(const std::string& name) const {
    fs::create_directories(dir_ / name);
    return dir_ / name;
  }
  static void write_text(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

  fs::path dir_;
};

// Every error is one line that starts with the spec.
void expect_one_line_error(const std::string& spec, const std::string& error,
                           const std::string& contains) {
  EXPECT_EQ(error.rfind(spec, 0), 0u) << error;
  EXPECT_NE(error.find(contains), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
}

TEST(SourceSpec, ParsesEveryKind) {
  using camera::SourceKind;
  const auto dir = camera::parse_source_spec("dir:/data/cam0_*.png");
  EXPECT_EQ(dir.kind, SourceKind::kFolder);
  EXPECT_EQ(dir.location, "/data/cam0_*.png");
  const auto video = camera::parse_source_spec("video:a:b.avi");  // only the first colon splits
  EXPECT_EQ(video.kind, SourceKind::kVideo);
  EXPECT_EQ(video.location, "a:b.avi");
  EXPECT_EQ(camera::parse_source_spec("v4l2:3").location, "/dev/video3");
  EXPECT_EQ(camera::parse_source_spec("v4l2:/dev/video12").location, "/dev/video12");
  EXPECT_EQ(camera::parse_source_spec("synthetic").kind, SourceKind::kSynthetic);
  EXPECT_EQ(camera::parse_source_spec("synthetic").location, "");
  EXPECT_EQ(camera::parse_source_spec("synthetic:flat").location, "flat");

  expect_one_line_error("unknown camera source 'usb:0'",
                        error_of([] { camera::parse_source_spec("usb:0"); }), "v4l2:N");
  expect_one_line_error("unknown camera source '/data/cam0'",
                        error_of([] { camera::parse_source_spec("/data/cam0"); }), "dir:");
  expect_one_line_error("dir:", error_of([] { camera::parse_source_spec("dir:"); }),
                        "needs a folder");
  expect_one_line_error("video:", error_of([] { camera::parse_source_spec("video:"); }),
                        "needs a video file");
  expect_one_line_error("synthetic", error_of([] { camera::make_frame_source("synthetic"); }),
                        "papertrack::sim");
}

TEST_F(FrameSources, FolderInNaturalOrderWithEveryLayoutConvertedToGrey) {
  const fs::path cam = folder("cam3");
  // f1: grey; f2: 16-bit grey; f10: BGR colour; plus files that are not frames.
  cv::imwrite((cam / "f1.png").string(), numbered_grey(0));
  cv::Mat wide;
  numbered_grey(1).convertTo(wide, CV_16U, 256.0);
  wide += cv::Scalar(100);  // a low byte that rounds down: 8-bit is the top byte
  cv::imwrite((cam / "f2.png").string(), wide);
  cv::Mat colour(48, 64, CV_8UC3, cv::Scalar(200, 40, 90));
  cv::imwrite((cam / "f10.png").string(), colour);
  write_text(cam / "notes.txt", "not an image");
  cv::imwrite((cam / ".hidden.png").string(), numbered_grey(5));
  fs::create_directories(cam / "sub.png");  // a folder with an image's name

  camera::ImageFolderSource source(cam.string());
  ASSERT_EQ(source.files().size(), 3u);
  EXPECT_EQ(source.files()[0].filename(), "f1.png");
  EXPECT_EQ(source.files()[1].filename(), "f2.png");
  EXPECT_EQ(source.files()[2].filename(), "f10.png");
  EXPECT_EQ(source.nominal_rate_hz(), 0.0);
  EXPECT_NE(source.describe().find("3 images"), std::string::npos) << source.describe();

  std::vector<camera::Frame> frames;
  while (auto f = source.next())
    frames.push_back(std::move(*f));
  EXPECT_FALSE(source.next().has_value());  // stays at the end
  ASSERT_EQ(frames.size(), 3u);
  cv::Mat expected_colour;
  cv::cvtColor(colour, expected_colour, cv::COLOR_BGR2GRAY);
  const cv::Mat expected[] = {numbered_grey(0), numbered_grey(1), expected_colour};
  for (std::size_t k = 0; k < frames.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(frames[k].frame_number, static_cast<std::int64_t>(k));
    EXPECT_EQ(frames[k].camera_id, "cam3");
    EXPECT_EQ(frames[k].grey.type(), CV_8UC1);
    EXPECT_TRUE(frames[k].grey.isContinuous());
    EXPECT_EQ(cv::norm(frames[k].grey, expected[k], cv::NORM_INF), 0.0);
    if (k > 0) {
      EXPECT_GE(frames[k].capture_time_s, frames[k - 1].capture_time_s);
    }
  }
  EXPECT_EQ(source.skipped_frames(), 0);
}

TEST_F(FrameSources, GlobPatternTakesTheMatchingFilesAndNamesTheCameraByTheirFolder) {
  const fs::path d = folder("rec");
  for (const char* name : {"cam0_2.png", "cam0_10.png", "cam0_1.png", "cam1_1.png"}) {
    cv::imwrite((d / name).string(), numbered_grey(static_cast<int>(std::strlen(name))));
  }
  camera::SourceOptions options;
  options.rate_hz = 15;
  const auto source = camera::make_frame_source("dir:" + (d / "cam0_*.png").string(), options);
  std::vector<std::string> names;
  std::vector<double> times;
  while (auto f = source->next()) {
    EXPECT_EQ(f->camera_id, "rec");
    times.push_back(f->stream_time_s);
  }
  const auto& files = dynamic_cast<const camera::ImageFolderSource&>(*source).files();
  for (const auto& f : files)
    names.push_back(f.filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"cam0_1.png", "cam0_2.png", "cam0_10.png"}));
  ASSERT_EQ(times.size(), 3u);
  EXPECT_DOUBLE_EQ(times[2], 2.0 / 15);
  EXPECT_EQ(source->nominal_rate_hz(), 15.0);

  camera::SourceOptions named;
  named.camera_id = "left";
  EXPECT_EQ(camera::ImageFolderSource((d / "cam1_?.png").string(), named).next()->camera_id,
            "left");
}

TEST_F(FrameSources, FolderErrorsAreOneLine) {
  const fs::path empty = folder("empty");
  write_text(empty / "readme.txt", "no images here");
  const fs::path file = dir_ / "single.png";
  cv::imwrite(file.string(), numbered_grey(0));
  const std::string missing = (dir_ / "absent").string();
  expect_one_line_error("dir:" + missing,
                        error_of([&] { camera::make_frame_source("dir:" + missing); }),
                        "no such folder");
  expect_one_line_error("dir:" + empty.string(),
                        error_of([&] { camera::make_frame_source("dir:" + empty.string()); }),
                        "no image files in the folder");
  expect_one_line_error("dir:" + file.string(),
                        error_of([&] { camera::make_frame_source("dir:" + file.string()); }),
                        "not a folder");
  const std::string pattern = (dir_ / "nothing_*.png").string();
  expect_one_line_error("dir:" + pattern,
                        error_of([&] { camera::make_frame_source("dir:" + pattern); }),
                        "no file matches");
  camera::SourceOptions paced;
  paced.paced = true;
  expect_one_line_error("dir:" + dir_.string(),
                        error_of([&] { camera::make_frame_source("dir:" + dir_.string(), paced); }),
                        "pacing needs a frame rate");
}

TEST_F(FrameSources, UnreadableFileInTheMiddleIsSkippedWithACountedWarningOrStops) {
  const fs::path d = folder("cam0");
  cv::imwrite((d / "000000.png").string(), numbered_grey(0));
  write_text(d / "000001.png", "garbage, not a PNG");
  cv::imwrite((d / "000002.png").string(), numbered_grey(2, {32, 32}));  // another size
  cv::imwrite((d / "000003.png").string(), numbered_grey(3));

  std::vector<std::string> warnings;
  camera::SourceOptions options;
  options.warn = [&](const std::string& w) { warnings.push_back(w); };
  camera::ImageFolderSource source(d.string(), options);
  std::vector<std::int64_t> numbers;
  while (auto f = source.next()) {
    numbers.push_back(f->frame_number);
    EXPECT_EQ(cv::norm(f->grey, numbered_grey(static_cast<int>(f->frame_number)), cv::NORM_INF),
              0.0);
  }
  EXPECT_EQ(numbers, (std::vector<std::int64_t>{0, 3}));  // file k is still frame k
  EXPECT_EQ(source.skipped_frames(), 2);
  ASSERT_EQ(warnings.size(), 2u);
  expect_one_line_error("dir:" + d.string(), warnings[0], "skipped 000001.png (frame 1)");
  expect_one_line_error("dir:" + d.string(), warnings[1], "32x32 differs from the first");
  EXPECT_NE(warnings[1].find("[2 skipped]"), std::string::npos) << warnings[1];

  options.on_unreadable = camera::OnUnreadableFrame::kStop;
  camera::ImageFolderSource strict(d.string(), options);
  ASSERT_TRUE(strict.next().has_value());
  expect_one_line_error("dir:" + d.string(), error_of([&] { strict.next(); }), "000001.png");

  // Nothing readable at all is an error, not an empty stream.
  const fs::path bad = folder("bad");
  write_text(bad / "a.png", "x");
  write_text(bad / "b.jpg", "y");
  camera::SourceOptions quiet;
  quiet.warn = [](const std::string&) {};
  camera::ImageFolderSource hopeless(bad.string(), quiet);
  expect_one_line_error("dir:" + bad.string(), error_of([&] { hopeless.next(); }),
                        "none of the 2 files");
}

TEST_F(FrameSources, PacedFolderDeliversAtItsRate) {
  const fs::path d = folder("cam0");
  for (int k = 0; k < 4; ++k)
    cv::imwrite((d / (std::to_string(k) + ".png")).string(), numbered_grey(k));
  camera::SourceOptions options;
  options.rate_hz = 20;
  options.paced = true;
  camera::ImageFolderSource source(d.string(), options);
  std::vector<double> captured;
  while (auto f = source.next())
    captured.push_back(f->capture_time_s);
  ASSERT_EQ(captured.size(), 4u);
  EXPECT_GE(captured.back() - captured.front(), 3 / 20.0 - 1e-3);
  EXPECT_NE(source.describe().find("20 Hz, paced"), std::string::npos) << source.describe();
}

TEST(Pacer, WaitsForTheScheduleAndRestartsItWhenFarBehind) {
  camera::Pacer pacer(50);  // 20 ms period
  const auto t0 = std::chrono::steady_clock::now();
  pacer.wait_until_due(10);  // starts the schedule
  pacer.wait_until_due(12);  // due 40 ms after the start
  const auto t1 = std::chrono::steady_clock::now();
  EXPECT_GE(std::chrono::duration<double>(t1 - t0).count(), 0.040 - 1e-3);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));  // the consumer stalls
  pacer.wait_until_due(13);  // late by far more than a period: restarts here, no wait
  const auto t2 = std::chrono::steady_clock::now();
  pacer.wait_until_due(14);  // a full period after the restart, not at once (no burst)
  const auto t3 = std::chrono::steady_clock::now();
  EXPECT_GE(std::chrono::duration<double>(t3 - t2).count(), 0.020 - 1e-3);
  camera::Pacer never(0);
  never.wait_until_due(0);
  never.wait_until_due(1000000);  // would be hours at any rate
}

TEST_F(FrameSources, VideoFileFramesInOrder) {
  const fs::path file = dir_ / "left.avi";
  {
    cv::VideoWriter writer(file.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                           cv::Size(64, 48), false);
    if (!writer.isOpened()) GTEST_SKIP() << "OpenCV cannot write MJPG in .avi here";
    for (int k = 0; k < 6; ++k)
      writer.write(numbered_grey(k));
  }
  const auto source = camera::make_frame_source("video:" + file.string());
  EXPECT_DOUBLE_EQ(source->nominal_rate_hz(), 10.0);
  EXPECT_NE(source->describe().find("6 frames"), std::string::npos) << source->describe();
  int k = 0;
  while (auto f = source->next()) {
    SCOPED_TRACE(k);
    EXPECT_EQ(f->frame_number, k);
    EXPECT_EQ(f->camera_id, "left");
    ASSERT_EQ(f->grey.type(), CV_8UC1);
    EXPECT_EQ(f->grey.size(), cv::Size(64, 48));
    EXPECT_LE(cv::norm(f->grey, numbered_grey(k), cv::NORM_INF), 6.0);  // JPEG's loss
    EXPECT_NEAR(f->stream_time_s, k / 10.0, 1e-6);
    ++k;
  }
  EXPECT_EQ(k, 6);

  camera::SourceOptions fast;
  fast.rate_hz = 50;
  fast.paced = true;
  const auto paced = camera::make_frame_source("video:" + file.string(), fast);
  EXPECT_DOUBLE_EQ(paced->nominal_rate_hz(), 50.0);
  const double first = paced->next()->capture_time_s;
  double last = first;
  while (auto f = paced->next())
    last = f->capture_time_s;
  EXPECT_GE(last - first, 5 / 50.0 - 1e-3);
}

TEST_F(FrameSources, VideoAndDeviceErrorsAreOneLine) {
  const std::string missing = (dir_ / "absent.avi").string();
  expect_one_line_error("video:" + missing,
                        error_of([&] { camera::make_frame_source("video:" + missing); }),
                        "no such file");
  const fs::path text = dir_ / "notes.avi";
  write_text(text, "this is not a video at all");
  expect_one_line_error("video:" + text.string(),
                        error_of([&] { camera::make_frame_source("video:" + text.string()); }),
                        "cannot open as a video");
  expect_one_line_error("video:" + dir_.string(),
                        error_of([&] { camera::make_frame_source("video:" + dir_.string()); }),
                        "not a regular file");

  int absent = 90;
  while (fs::exists("/dev/video" + std::to_string(absent)))
    ++absent;
  const std::string device = "/dev/video" + std::to_string(absent);
  expect_one_line_error("v4l2:" + device, error_of([&] {
                          camera::make_frame_source("v4l2:" + std::to_string(absent));
                        }),
                        "no such device");
  expect_one_line_error("v4l2:" + text.string(),
                        error_of([&] { camera::make_frame_source("v4l2:" + text.string()); }),
                        "not a device");
  // A character device that is no camera.
  expect_one_line_error("v4l2:/dev/null",
                        error_of([&] { camera::make_frame_source("v4l2:/dev/null"); }),
                        "cannot open");
}

// ---- the synthetic camera ------------------------------------------------------------------

struct SyntheticWorld {
  markers::SheetLayout layout = markers::SheetLayout::make({});
  geometry::CameraRig rig =
      geometry::load_rig(std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/rig/default");
  std::shared_ptr<const sim::Scenario> flat = sim::make_scenario("flat", 4);
  sim::MeshRenderer renderer{layout};  // shared by the tests' sources: textures are built once
};
const SyntheticWorld& world() {
  static const SyntheticWorld w;
  return w;
}

sim::SyntheticCameraSource synthetic(std::shared_ptr<const sim::Scenario> scenario,
                                     const std::string& camera_id,
                                     sim::SyntheticCameraOptions options = {}) {
  const auto* cam = world().rig.find(camera_id);
  if (!cam) throw std::runtime_error("no camera " + camera_id);
  return sim::SyntheticCameraSource(std::move(scenario), world().layout, *cam, std::move(options),
                                    world().renderer);
}

TEST(SyntheticCamera, DeterministicForASeedWithFreshNoisePerFrameAndCamera) {
  sim::SyntheticCameraOptions options;
  options.seed = 7;
  options.frame_count = 2;
  options.with_truth = false;
  auto a = synthetic(world().flat, "cam0", options);
  auto b = synthetic(world().flat, "cam0", options);
  options.seed = 8;
  auto c = synthetic(world().flat, "cam0", options);
  EXPECT_EQ(a.nominal_rate_hz(), 15.0);  // the camera's
  EXPECT_EQ(a.describe(), "synthetic:flat (camera cam0, 1280x960, 15 Hz, seed 7, unpaced)");

  std::vector<cv::Mat> frames;
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE(k);
    const auto fa = a.next(), fb = b.next(), fc = c.next();
    ASSERT_TRUE(fa && fb && fc);
    EXPECT_EQ(fa->frame_number, k);
    EXPECT_EQ(fa->camera_id, "cam0");
    EXPECT_DOUBLE_EQ(fa->stream_time_s, k / 15.0);
    ASSERT_EQ(fa->grey.type(), CV_8UC1);
    EXPECT_EQ(fa->grey.size(), cv::Size(1280, 960));
    EXPECT_EQ(cv::norm(fa->grey, fb->grey, cv::NORM_INF), 0.0);  // same seed: bit for bit
    EXPECT_GT(cv::norm(fa->grey, fc->grey, cv::NORM_L1), 0.0);   // another seed: other noise
    frames.push_back(fa->grey);
  }
  EXPECT_FALSE(a.next().has_value());  // frame_count reached
  // A static scene: the frames differ by their noise only.
  cv::Mat diff;
  cv::absdiff(frames[0], frames[1], diff);
  EXPECT_GT(cv::countNonZero(diff), 1000);
  EXPECT_LT(cv::mean(diff)[0], 4.0);
  EXPECT_NE(sim::synthetic_frame_seed(7, "cam0", 0), sim::synthetic_frame_seed(7, "cam1", 0));
}

// The truth a synthetic frame comes with is where the detector finds the markers.
class SyntheticTruth : public ::testing::TestWithParam<const char*> {};

TEST_P(SyntheticTruth, ProjectsWhereTheDetectorFindsTheDots) {
  auto source = synthetic(world().flat, GetParam());
  const auto frame = source.next();
  ASSERT_TRUE(frame.has_value());
  const sim::FrameTruth* truth = source.last_truth();
  ASSERT_NE(truth, nullptr);
  ASSERT_EQ(truth->cameras.size(), 1u);
  const sim::CameraTruth& seen = truth->cameras[0];
  EXPECT_EQ(seen.camera_id, GetParam());
  ASSERT_NE(source.last_world(), nullptr);
  EXPECT_EQ(source.last_world()->time_s, 0.0);

  vision::MarkerDetector detector;
  const auto found = detector.detect(vision::view_of(frame->grey));
  int fully_visible = 0, found_fully_visible = 0, dots = 0;
  double sum_sq = 0, worst = 0;
  for (std::size_t m = 0; m < truth->markers.size(); ++m) {
    if (seen.markers[m].fully_visible) ++fully_visible;
  }
  for (const vision::DetectedMarker& d : found) {
    std::size_t m = 0;
    while (m < truth->markers.size() && truth->markers[m].marker_id != d.id)
      ++m;
    ASSERT_LT(m, truth->markers.size()) << "detected id " << d.id << " is not on the sheet";
    const sim::MarkerView& view = seen.markers[m];
    EXPECT_TRUE(view.fully_visible) << "marker " << d.id << " detected but not fully visible";
    EXPECT_EQ(d.face, view.face) << d.id;
    if (view.fully_visible) ++found_fully_visible;
    const sim::MarkerTruth& mt = truth->markers[m];
    ASSERT_EQ(static_cast<std::size_t>(d.dot_count), mt.point_count - 5) << d.id;
    for (const vision::DetectedDot& dot : d.dots()) {
      const sim::PointView* match = nullptr;
      for (std::size_t p = mt.first_point + 5; p < mt.first_point + mt.point_count; ++p) {
        const sim::TruthPoint& tp = truth->points[p];
        if (tp.bar == dot.bar && tp.index == dot.index) match = &seen.points[p];
      }
      ASSERT_NE(match, nullptr) << d.id << " bar " << dot.bar << " dot " << dot.index;
      const double e =
          std::hypot(dot.center_px.x - match->pixel_px.x(), dot.center_px.y - match->pixel_px.y());
      sum_sq += e * e;
      worst = std::max(worst, e);
      ++dots;
    }
  }
  const double rms = dots ? std::sqrt(sum_sq / dots) : 0.0;
  std::printf(
      "flat seed 4, %s: %d of %d fully visible markers found, %d dots, RMS %.3f px, "
      "max %.3f px\n",
      GetParam(), found_fully_visible, fully_visible, dots, rms, worst);
  EXPECT_GE(fully_visible, 10);  // the sheet is in the camera's view
  EXPECT_GE(found_fully_visible, fully_visible - 1);
  EXPECT_LE(rms, 0.3);
}
// cam0 looks straight down; cam1 is tilted by 20 degrees.
INSTANTIATE_TEST_SUITE_P(DefaultRig, SyntheticTruth, ::testing::Values("cam0", "cam1"));

/// The time at which the scenario's sheet moves the most in `camera`'s image over one exposure
/// (its motion, px: the motion kernel times the sub-frames), sampled every 0.1 s.
std::pair<double, double> fastest_moment(const std::shared_ptr<const sim::Scenario>& scenario,
                                         const geometry::PinholeCamera& camera,
                                         const sim::FrameEffects& effects) {
  const sim::WorldFeed feed = [&](double t) -> std::optional<sim::WorldState> {
    return scenario->at(t);
  };
  double t = 0, motion = 0;
  for (double at = 0.1; at < scenario->duration_s(); at += 0.1) {
    const sim::Exposure e = sim::plan_exposure(&feed, at, scenario->at(at), camera, effects);
    const double m = e.effects.motion_blur_px.norm() * static_cast<double>(e.sub_frames.size());
    if (m > motion) t = at, motion = m;
  }
  return {t, motion};
}

// Issue 15: a scenario's frame is the camera's exposure centred on its time. A still sheet is
// one render in focus (the table's distance); a moving one is smeared along its image motion
// and the frame differs from the instant; a live feed, which only knows the present, is asked
// once per frame; the capture stamp is the exposure's middle.
TEST(SyntheticCamera, ExposureIntegratesAMovingSheet) {
  const auto* cam = world().rig.find("cam0");
  ASSERT_NE(cam, nullptr);
  const sim::FrameEffects effects = sim::typical_camera_effects();
  const std::shared_ptr<const sim::Scenario> slide = sim::make_scenario("slide", 1);
  const sim::WorldFeed feed = [&](double t) -> std::optional<sim::WorldState> {
    return slide->at(t);
  };
  const sim::WorldFeed still_feed = [&](double t) -> std::optional<sim::WorldState> {
    return world().flat->at(t);
  };
  const sim::Exposure still =
      sim::plan_exposure(&still_feed, 0.5, world().flat->at(0.5), *cam, effects);
  EXPECT_EQ(still.sub_frames.size(), 1u);
  EXPECT_EQ(still.effects.motion_blur_px.norm(), 0.0);
  EXPECT_LT(still.effects.defocus_radius_px, 0.1);  // focused on the table
  // The slide moves the sheet across the table: its fastest moment.
  const auto [t, motion] = fastest_moment(slide, *cam, effects);
  ASSERT_GT(motion, 0.5) << "the slide never moves";
  const sim::Exposure moving = sim::plan_exposure(&feed, t, slide->at(t), *cam, effects);
  const sim::Exposure live = sim::plan_exposure(nullptr, t, slide->at(t), *cam, effects);
  EXPECT_EQ(live.sub_frames.size(), 1u);
  EXPECT_EQ(live.effects.motion_blur_px.norm(), 0.0);
  sim::MeshRenderer renderer = world().renderer;
  const cv::Mat instant = renderer.render(slide->at(t), *cam, effects, 3);
  const cv::Mat exposed = renderer.render_exposure(moving.sub_frames, *cam, moving.effects, 3);
  cv::Mat diff;
  cv::absdiff(instant, exposed, diff);
  // The same noise (same seed), so what differs is the smear along the printed edges.
  EXPECT_GT(cv::countNonZero(diff > 4), 500) << "motion " << motion << " px";
  // The source stamps the exposure's middle: half of 10 ms before the read-out.
  sim::SyntheticCameraOptions options;
  options.frame_count = 1;
  sim::SyntheticCameraSource source(slide, world().layout, *cam, options, world().renderer);
  const double before = camera::steady_clock_s();
  const auto frame = source.next();
  const double after = camera::steady_clock_s();
  ASSERT_TRUE(frame);
  EXPECT_LE(frame->capture_time_s, after - 0.005 + 1e-6);
  EXPECT_GE(frame->capture_time_s, before - 0.005 - 1e-6);
}

// A live feed (the simulator's WorldState topic) only knows the present: the source takes the
// motion over the exposure from its last two states (sim::RecentWorld), so that the frame of a
// moving sheet is smeared as the scenario's exposure is, not an instant.
TEST(SyntheticCamera, ALiveFeedsFramesIntegrateItsMotion) {
  const auto* cam = world().rig.find("cam0");
  ASSERT_NE(cam, nullptr);
  const std::shared_ptr<const sim::Scenario> slide = sim::make_scenario("slide", 1);
  // The slide's fastest moment, as in ExposureIntegratesAMovingSheet.
  const sim::WorldFeed timed = [&](double t) -> std::optional<sim::WorldState> {
    return slide->at(t);
  };
  const sim::FrameEffects effects = sim::typical_camera_effects();
  const auto [t, motion] = fastest_moment(slide, *cam, effects);
  ASSERT_GT(motion, 0.5) << "the slide never moves";
  // Two frames of a feed 1/30 s apart, ending at t.
  int calls = 0;
  const sim::WorldFeed live = [&](double) -> std::optional<sim::WorldState> {
    return slide->at(t - (calls++ == 0 ? 1.0 / 30.0 : 0.0));
  };
  sim::SyntheticCameraOptions options;
  options.rate_hz = 30;
  sim::SyntheticCameraSource source(live, "live world", world().layout, *cam, options,
                                    world().renderer);
  ASSERT_TRUE(source.next());
  const auto frame = source.next();
  ASSERT_TRUE(frame);
  sim::MeshRenderer renderer = world().renderer;
  const std::uint32_t seed = sim::synthetic_frame_seed(options.seed, "cam0", 1);
  const sim::Exposure exposure = sim::plan_exposure(&timed, t, slide->at(t), *cam, effects);
  const cv::Mat exposed =
      renderer.render_exposure(exposure.sub_frames, *cam, exposure.effects, seed);
  const cv::Mat instant = renderer.render(slide->at(t), *cam, effects, seed);
  cv::Mat from_instant, from_exposed;
  cv::absdiff(frame->grey, instant, from_instant);
  cv::absdiff(frame->grey, exposed, from_exposed);
  const int off_instant = cv::countNonZero(from_instant > 4);
  const int off_exposed = cv::countNonZero(from_exposed > 4);
  EXPECT_GT(off_instant, 500) << "the live frame is the instant: no motion blur";
  EXPECT_LT(off_exposed, off_instant / 5) << "motion " << motion << " px";
}

TEST(SyntheticCamera, FilmsALiveFeedUntilItEnds) {
  const auto* cam = world().rig.find("cam2");
  ASSERT_NE(cam, nullptr);
  int calls = 0;
  std::vector<double> asked;
  sim::WorldFeed feed = [&](double t_s) -> std::optional<sim::WorldState> {
    asked.push_back(t_s);
    if (calls++ == 2) return std::nullopt;
    sim::WorldState s = world().flat->at(0);
    s.time_s = 40.0 + calls;  // a live feed's own clock
    return s;
  };
  sim::SyntheticCameraOptions options;
  options.rate_hz = 30;  // overrides the camera's 15 Hz
  sim::SyntheticCameraSource source(feed, "live world", world().layout, *cam, options,
                                    world().renderer);
  EXPECT_EQ(source.nominal_rate_hz(), 30.0);
  const auto f0 = source.next(), f1 = source.next();
  ASSERT_TRUE(f0 && f1);
  EXPECT_FALSE(source.next().has_value());
  EXPECT_EQ(asked, (std::vector<double>{0.0, 1 / 30.0, 2 / 30.0}));
  EXPECT_EQ(f0->stream_time_s, 41.0);
  EXPECT_EQ(f1->stream_time_s, 42.0);
  EXPECT_EQ(f1->camera_id, "cam2");
  EXPECT_EQ(source.last_truth()->time_s, 42.0);
}

TEST(SyntheticCamera, BadWorldsAndSettingsAreOneLineErrors) {
  const auto* cam = world().rig.find("cam0");
  ASSERT_NE(cam, nullptr);
  // A state whose sheet is not the layout's (a live feed gone wrong).
  sim::WorldFeed wrong = [](double) -> std::optional<sim::WorldState> {
    sim::WorldState s = world().flat->at(0);
    s.sheet.width_mm = 100;
    return s;
  };
  sim::SyntheticCameraSource bad(wrong, "live", world().layout, *cam, {}, world().renderer);
  const std::string error = error_of([&] { bad.next(); });
  expect_one_line_error("synthetic:live: frame 0: ", error, "");

  const geometry::PinholeCamera no_rate(cam->id(), cam->intrinsics(), cam->world_T_camera());
  expect_one_line_error("synthetic: camera cam0 states no frame rate", error_of([&] {
                          sim::SyntheticCameraSource(world().flat, world().layout, no_rate, {},
                                                     world().renderer);
                        }),
                        "rate_hz");
  markers::SheetSpec letter;
  letter.width_mm = 215.9;
  letter.height_mm = 279.4;
  expect_one_line_error("synthetic: the renderer was built for another sheet", error_of([&] {
                          sim::SyntheticCameraSource(world().flat,
                                                     markers::SheetLayout::make(letter), *cam, {},
                                                     world().renderer);
                        }),
                        "");
}

TEST(SyntheticCamera, PacedAtItsRate) {
  sim::SyntheticCameraOptions options;
  options.paced = true;
  options.rate_hz = 4;  // 250 ms: far more than a render, even the first (ray table)
  options.frame_count = 3;
  options.with_truth = false;
  auto source = synthetic(world().flat, "cam1", options);
  std::vector<double> captured;
  const double first_call_s = camera::steady_clock_s();  // the schedule starts at the first frame
  for (;;) {
    const double before_s = camera::steady_clock_s();
    auto f = source.next();
    if (!f) break;
    // Stamped at the end of the render: within the call.
    EXPECT_GE(f->capture_time_s, before_s);
    EXPECT_LE(f->capture_time_s, camera::steady_clock_s());
    captured.push_back(f->capture_time_s);
  }
  ASSERT_EQ(captured.size(), 3u);
  // Frame 2 is due 2 periods after the first call, and stamped once rendered after that.
  EXPECT_GE(captured[2] - first_call_s, 2 / 4.0 - 1e-3);
  EXPECT_NE(source.describe().find("4 Hz, seed 1, paced"), std::string::npos) << source.describe();
}

}  // namespace
}  // namespace papertrack
