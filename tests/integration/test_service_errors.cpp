// Bad input to the services: a malformed or missing DDS configuration, a missing calibration, an
// unknown camera (a one-line error and exit status 1), and Paper2D samples no camera could have
// sent (dropped, counted in the modeller's status line, the modeller keeps running). Every
// process is a ChildProcess (stopped by its destructor also when an assertion fails) or bounded
// by timeout(1). Domain ids 175-179.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include "papertrack/dds/convert_detections.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/process/child_process.hpp"
#include "support/run_program.hpp"
#include "support/scratch.hpp"

namespace {

using namespace std::chrono_literals;
using namespace papertrack;
using papertrack::testing::run_program;
using papertrack::testing::scratch_dir;

std::string loopback() {
  return std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/dds/loopback.xml";
}

papertrack::testing::ProgramResult run_bounded(const std::string& program,
                                               std::vector<std::string> args,
                                               const std::filesystem::path& dir) {
  args.insert(args.begin(), {"30", program});
  return run_program("timeout", args, dir);
}

/// The last non-empty line of a text.
std::string last_line(const std::string& text) {
  std::stringstream ss(text);
  std::string line, last;
  while (std::getline(ss, line))
    if (!line.empty()) last = line;
  return last;
}

void expect_one_line_error(const papertrack::testing::ProgramResult& r, const std::string& program,
                           const std::string& mentions) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const std::string line = last_line(r.err);
  EXPECT_EQ(line.rfind(program + ": ", 0), 0u) << r.err;
  EXPECT_NE(line.find(mentions), std::string::npos) << r.err;
}

TEST(ServiceErrors, MalformedConfigurationFile) {
  const auto dir = scratch_dir("config");
  const auto bad = dir / "bad.xml";
  std::ofstream(bad) << "<CycloneDDS><Domain><General><NoSuchElement>1</NoSuchElement>"
                        "</General></Domain></CycloneDDS>";
  for (const auto& [program, name] :
       {std::pair{std::string(CAPTURE_PROGRAM), "papertrack-capture"},
        std::pair{std::string(MODELLER_PROGRAM), "papertrack-modeller"}}) {
    std::vector<std::string> args{"--domain", "175", "--config", bad.string()};
    if (std::string(name) == "papertrack-capture")
      args.insert(args.end(), {"--camera", "cam0", "--source", "synthetic"});
    expect_one_line_error(run_bounded(program, args, dir), name, "DDS domain 175");
  }
  expect_one_line_error(
      run_bounded(SIM_PROGRAM,
                  {"run", "--scenario", "flat", "--domain", "175", "--config", bad.string()}, dir),
      "papertrack-sim", "DDS domain 175");
}

TEST(ServiceErrors, MissingConfigurationFile) {
  const auto dir = scratch_dir("missing_config");
  expect_one_line_error(
      run_bounded(MODELLER_PROGRAM, {"--domain", "175", "--config", (dir / "none.xml").string()},
                  dir),
      "papertrack-modeller", "none.xml");
}

TEST(ServiceErrors, MissingCalibration) {
  const auto dir = scratch_dir("calibration");
  // No rig folder at all.
  expect_one_line_error(run_bounded(CAPTURE_PROGRAM,
                                    {"--camera", "cam0", "--source", "synthetic", "--rig",
                                     (dir / "no_rig").string(), "--domain", "175"},
                                    dir),
                        "papertrack-capture", "no_rig");
  // A rig without this camera's file.
  const auto rig = dir / "rig";
  std::filesystem::create_directories(rig);
  const auto source = std::filesystem::path(PAPERTRACK_SOURCE_DIR) / "deploy/rig/default";
  for (const auto& entry : std::filesystem::directory_iterator(source))
    if (entry.path().filename() != "cam4.yaml")
      std::filesystem::copy_file(entry.path(), rig / entry.path().filename());
  expect_one_line_error(run_bounded(CAPTURE_PROGRAM,
                                    {"--camera", "cam4", "--source", "synthetic", "--rig",
                                     rig.string(), "--domain", "175"},
                                    dir),
                        "papertrack-capture", "cam4");
}

TEST(ServiceErrors, UnknownCamera) {
  const auto dir = scratch_dir("unknown_camera");
  const auto r = run_bounded(CAPTURE_PROGRAM,
                             {"--camera", "cam9", "--source", "synthetic", "--domain", "175"}, dir);
  expect_one_line_error(r, "papertrack-capture", "cam9");
  EXPECT_NE(r.err.find("cam0"), std::string::npos) << "the known cameras are named: " << r.err;
}

TEST(ServiceErrors, UnknownSourceAndModelAreUsageErrors) {
  const auto dir = scratch_dir("usage");
  EXPECT_EQ(run_bounded(CAPTURE_PROGRAM, {"--camera", "cam0", "--source", "ftp:x"}, dir).exit_code,
            1);
  EXPECT_EQ(run_bounded(MODELLER_PROGRAM, {"--model", "clay"}, dir).exit_code, 2);
  EXPECT_EQ(run_bounded(SIM_PROGRAM, {"run", "--scenario", "origami"}, dir).exit_code, 2);
}

std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Waits until the modeller's log holds `text`.
bool log_shows(const std::filesystem::path& log, const std::string& text,
               std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (read_file(log).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

TEST(ServiceErrors, MalformedPaper2DIsDroppedAndCounted) {
  const auto dir = scratch_dir("paper2d");
  const auto log = dir / "modeller.out";
  process::ChildProcess modeller = process::ChildProcess::spawn(
      {{MODELLER_PROGRAM, "--domain", "176", "--config", loopback(), "--rig",
        std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/rig/default", "--status-period", "0.2"},
       {},
       log,
       dir / "modeller.err"});
  auto participant = dds::Participant::create(dds::DomainConfig::loopback(176), "test writer");
  dds::Topic<dds::Paper2DMsg> topic(participant);
  dds::Writer<dds::Paper2DMsg> writer(participant, topic);
  ASSERT_TRUE(writer.wait_for_readers(1, 20s)) << read_file(dir / "modeller.err");

  const markers::SheetLayout layout = markers::SheetLayout::make({});
  // A marker as the detector would report it: every dot of its code, inside the image.
  auto marker_of = [&](const markers::PlacedMarker& placed) {
    vision::DetectedMarker m;
    m.id = placed.id;
    m.code = placed.code;
    m.center_px = {640, 480};
    for (int b = 0; b < 4; ++b)
      m.bars_px[static_cast<std::size_t>(b)] = {640, 470.0 + 7 * b};
    for (const auto& d : placed.dots)
      m.dot_storage[static_cast<std::size_t>(m.dot_count++)] = {
          d.bar, d.index, {600.0 + d.index * 5, 470.0 + d.bar * 7}};
    m.quality = 0.9;
    return m;
  };
  const markers::PlacedMarker* fewest = &layout.markers().front();
  for (const auto& p : layout.markers())
    if (p.dots.size() < fewest->dots.size()) fewest = &p;
  ASSERT_LT(fewest->dots.size(), static_cast<std::size_t>(vision::kMaxDotsPerMarker));

  auto send = [&](const std::string& camera, vision::DetectedMarker marker, std::uint64_t frame) {
    dds::Paper2DHeader h;
    h.camera_id = camera;
    h.frame_number = frame;
    h.capture_time_ns = dds::now_ns();
    h.width_px = 1280;
    h.height_px = 960;
    const std::vector<vision::DetectedMarker> markers{marker};
    writer.write(*dds::to_paper2d(h, markers), h.capture_time_ns);
  };

  vision::DetectedMarker unknown = marker_of(*fewest);
  unknown.id = 999;  // no such marker on the sheet
  send("cam0", unknown, 1);
  EXPECT_TRUE(log_shows(log, "unknown_marker=1", 10s)) << read_file(log);

  vision::DetectedMarker too_many = marker_of(*fewest);
  while (too_many.dot_count < vision::kMaxDotsPerMarker)
    too_many.dot_storage[static_cast<std::size_t>(too_many.dot_count++)] = {3, 4, {700, 500}};
  send("cam0", too_many, 2);
  EXPECT_TRUE(log_shows(log, "too_many_dots=1", 10s)) << read_file(log);

  vision::DetectedMarker nan = marker_of(*fewest);
  nan.dot_storage[0].center_px.x = std::numeric_limits<double>::quiet_NaN();
  send("cam0", nan, 3);
  EXPECT_TRUE(log_shows(log, "non_finite=1", 10s)) << read_file(log);

  send("cam7", marker_of(*fewest), 4);  // no calibration for cam7
  EXPECT_TRUE(log_shows(log, "unknown_camera=1", 10s)) << read_file(log);

  EXPECT_TRUE(log_shows(log, "dropped 4:", 5s)) << read_file(log);
  EXPECT_TRUE(modeller.running()) << read_file(dir / "modeller.err");
  EXPECT_EQ(modeller.stop(), 0) << "the modeller stops cleanly on SIGTERM";
}

}  // namespace
