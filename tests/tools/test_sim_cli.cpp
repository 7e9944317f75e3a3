// papertrack-sim as a user runs it: list, render (the files, their contents, determinism, the
// frames the synthetic camera gives), and bad command lines.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/ground_truth.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/synthetic_camera.hpp"
#include "support/run_program.hpp"

namespace papertrack {
namespace {

namespace fs = std::filesystem;

const std::string kSim = std::string(PAPERTRACK_BINARY_DIR) + "/services/sim/papertrack-sim";
const std::string kRig = std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/rig/default";

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class SimCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = testing::scratch_dir(std::string("sim_cli_") + info->name());
  }
  void TearDown() override { fs::remove_all(dir_); }
  testing::ProgramResult run(const std::vector<std::string>& args) {
    return testing::run_program(kSim, args, dir_);
  }
  // A failure: the exit code, and one line on stderr naming the program and the problem.
  void expect_failure(const std::vector<std::string>& args, int code, const std::string& says) {
    const auto r = run(args);
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_EQ(r.err.rfind("papertrack-sim: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  fs::path dir_;
};

TEST_F(SimCli, ListNamesEveryScenarioWithItsDescription) {
  const auto r = run({"list"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::size_t i = 0;
  const auto names = sim::scenario_names();
  while (std::getline(lines, line)) {
    ASSERT_LT(i, names.size()) << line;
    EXPECT_EQ(line.rfind(names[i] + " ", 0), 0u) << line;
    EXPECT_NE(line.find(sim::scenario_description(names[i])), std::string::npos) << line;
    ++i;
  }
  EXPECT_EQ(i, names.size());
}

TEST_F(SimCli, RenderWritesFramesRigLayoutAndGroundTruth) {
  const fs::path out = dir_ / "flat";
  fs::create_directories(out / "cam2");
  std::ofstream(out / "cam2" / "000007.png") << "a frame of an earlier, longer run";
  std::ofstream(out / "cam2" / "keep.txt") << "not ours";
  const auto r = run({"render", "--scenario", "flat", "--frames", "2", "--seed", "3", "--out",
                      out.string(), "--rig", kRig});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("flat (seed 3): 2 frames x 5 cameras at 15 Hz"), std::string::npos) << r.out;

  EXPECT_EQ(names_in(out), (std::vector<std::string>{"cam0", "cam1", "cam2", "cam3", "cam4",
                                                     "gt.json", "layout.json", "rig"}));
  const geometry::CameraRig committed = geometry::load_rig(kRig);
  for (const auto& camera : committed.cameras()) {
    SCOPED_TRACE(camera.id());
    std::vector<std::string> expected{"000000.png", "000001.png"};
    if (camera.id() == "cam2") expected.push_back("keep.txt");  // earlier frames went, not this
    EXPECT_EQ(names_in(out / camera.id()), expected);
    const cv::Mat png =
        cv::imread((out / camera.id() / "000001.png").string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(png.type(), CV_8UC1);
    EXPECT_EQ(png.size(), cv::Size(camera.width_px(), camera.height_px()));
  }
  // The rig is the one given, file for file.
  EXPECT_EQ(names_in(out / "rig"), names_in(kRig));
  for (const auto& name : names_in(kRig)) {
    EXPECT_EQ(read_file(out / "rig" / name), read_file(fs::path(kRig) / name)) << name;
  }
  const markers::SheetLayout layout = markers::SheetLayout::make({});
  EXPECT_EQ(read_file(out / "layout.json"), layout.to_json());

  const sim::GroundTruthFile gt = sim::ground_truth_from_json(read_file(out / "gt.json"));
  EXPECT_EQ(gt.header.scenario, "flat");
  EXPECT_EQ(gt.header.seed, 3u);
  EXPECT_EQ(gt.header.rig, "rig");
  EXPECT_EQ(gt.header.layout, "layout.json");
  ASSERT_EQ(gt.frames.size(), 2u);
  EXPECT_DOUBLE_EQ(gt.frames[1].truth.time_s, 1 / 15.0);
  ASSERT_EQ(gt.frames[1].truth.cameras.size(), 5u);
  EXPECT_EQ(gt.frames[1].truth.cameras[4].camera_id, "cam4");
  // The file's truth is the scenario's (to the file's rounding).
  const auto scenario = sim::make_scenario("flat", 3);
  const sim::FrameTruth fresh =
      sim::compute_ground_truth(scenario->at(1 / 15.0), layout, committed.cameras());
  ASSERT_EQ(fresh.points.size(), gt.frames[1].truth.points.size());
  for (std::size_t p = 0; p < fresh.points.size(); p += 37) {
    EXPECT_LT((fresh.points[p].world_m - gt.frames[1].truth.points[p].world_m).norm(), 1e-6);
    const auto& a = fresh.cameras[2].points[p];
    const auto& b = gt.frames[1].truth.cameras[2].points[p];
    EXPECT_EQ(a.flags, b.flags);
    if (a.visible()) {
      EXPECT_LT((a.pixel_px - b.pixel_px).norm(), 1e-3);
    }
  }

  // The frames are the synthetic camera's, bit for bit: what capture would see.
  sim::SyntheticCameraOptions options;
  options.seed = 3;
  options.with_truth = false;
  sim::SyntheticCameraSource cam2(
      std::shared_ptr<const sim::Scenario>(sim::make_scenario("flat", 3)), layout,
      *committed.find("cam2"), options);
  cam2.next();
  const auto frame1 = cam2.next();
  ASSERT_TRUE(frame1.has_value());
  const cv::Mat written = cv::imread((out / "cam2" / "000001.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::norm(written, frame1->grey, cv::NORM_INF), 0.0);

  // The same command again gives the same files.
  const std::string gt_first = read_file(out / "gt.json");
  const std::string png_first = read_file(out / "cam0" / "000000.png");
  const auto again = run({"render", "--scenario", "flat", "--frames", "2", "--seed", "3", "--out",
                          out.string(), "--rig", kRig});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(read_file(out / "gt.json"), gt_first);
  EXPECT_EQ(read_file(out / "cam0" / "000000.png"), png_first);
}

TEST_F(SimCli, RenderWithHandsHidingMarkers) {
  const fs::path out = dir_ / "pickup";
  const auto r = run({"render", "--scenario=pickup", "--frames=2", "--out", out.string(), "--hands",
                      "--hide", "0.5", "--fps", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 frames x 5 cameras at 2 Hz"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("extra hands hide"), std::string::npos) << r.out;
  const sim::GroundTruthFile gt = sim::ground_truth_from_json(read_file(out / "gt.json"));
  ASSERT_EQ(gt.frames.size(), 2u);
  EXPECT_DOUBLE_EQ(gt.frames[1].state.time_s, 0.5);
  // The scenario's grip plus at least one hiding hand, in the state and in the frames.
  EXPECT_GE(gt.frames[0].state.hands.size(), 2u);
  int hidden_by_hand = 0;
  for (const auto& camera : gt.frames[0].truth.cameras)
    for (const auto& p : camera.points)
      hidden_by_hand += (p.flags & sim::kHiddenByHand) ? 1 : 0;
  EXPECT_GT(hidden_by_hand, 0);
}

TEST_F(SimCli, MosaicWritesEveryViewSideBySide) {
  const fs::path grey = dir_ / "rig.png";
  auto r = run({"mosaic", "--scenario", "flat", "--out", grey.string(), "--rig", kRig});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("5 views"), std::string::npos) << r.out;
  const cv::Mat picture = cv::imread(grey.string(), cv::IMREAD_UNCHANGED);
  // Five 1280 x 960 views at a quarter, three to a row with 4 px gaps.
  ASSERT_EQ(picture.size(), cv::Size(4 + 3 * (320 + 4), 4 + 2 * (240 + 4)));
  EXPECT_EQ(picture.channels(), 1);
  // The fifth cell holds a view, the sixth is background.
  const cv::Rect fifth(4 + 324, 4 + 244, 320, 240), sixth(4 + 648, 4 + 244, 320, 240);
  EXPECT_LT(cv::mean(picture(fifth))[0], 250.0);
  EXPECT_NEAR(cv::mean(picture(sixth))[0], 255.0, 1e-6);

  const fs::path drawn = dir_ / "cam2.png";
  r = run({"mosaic", "--scenario", "flat", "--out", drawn.string(), "--rig", kRig, "--camera",
           "cam2", "--detections", "--scale", "0.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat one = cv::imread(drawn.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(one.size(), cv::Size(4 + 640 + 4, 4 + 480 + 4));
  EXPECT_EQ(one.channels(), 3);
  const auto at = r.out.find(" markers found");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_GE(std::stoi(r.out.substr(r.out.rfind(", ", at) + 2)), 10) << r.out;

  expect_failure({"mosaic", "--scenario", "flat", "--out", (dir_ / "x.png").string(), "--rig", kRig,
                  "--camera", "cam9"},
                 1, "no camera 'cam9'");
  expect_failure({"mosaic", "--scenario", "flat", "--out", (dir_ / "x.jpg").string()}, 2,
                 "ending in .png");
  expect_failure(
      {"mosaic", "--scenario", "flat", "--out", (dir_ / "x.png").string(), "--frames", "2"}, 2,
      "--frames is not an option of mosaic");
  expect_failure({"render", "--scenario", "flat", "--out", (dir_ / "y").string(), "--scale", "0.5"},
                 2, "--scale is not an option of render");
}

TEST_F(SimCli, BadCommandLinesAreUsageErrors) {
  const std::string out = (dir_ / "x").string();
  expect_failure({}, 2, "expected a command: list, render, calibration, mosaic or run");
  expect_failure({"draw"}, 2, "unknown command 'draw'");
  expect_failure({"list", "extra"}, 2, "unexpected argument 'extra'");
  expect_failure({"render", "--out", out}, 2, "--scenario is required");
  expect_failure({"render", "--scenario", "flat"}, 2, "--out is required");
  expect_failure({"render", "--scenario", "origami", "--out", out}, 2,
                 "unknown scenario 'origami' (flat, flipped, cylinder");
  expect_failure({"render", "--scenario", "flat", "--out", out, "--frames", "0"}, 2, "--frames");
  expect_failure({"render", "--scenario", "flat", "--out", out, "--frames", "1001"}, 2,
                 "--frames must be in [1, 1000]");
  expect_failure({"render", "--scenario", "flat", "--out", out, "--frames", "two"}, 2,
                 "--frames expects a whole number");
  expect_failure({"render", "--scenario", "flat", "--out", out, "--seed", "-1"}, 2, "--seed");
  expect_failure({"render", "--scenario", "flat", "--out", out, "--hide", "1.5"}, 2, "--hide");
  expect_failure({"render", "--scenario", "flat", "--out", out, "--fps", "0"}, 2, "--fps");
  expect_failure({"render", "--scenario", "flat", "--out", out, "--lens", "6mm"}, 2,
                 "unknown option --lens");
  expect_failure({"render", "--scenario", "flat", "--out", out, "--hands=yes"}, 2,
                 "--hands takes no value");
  expect_failure({"render", "--scenario", "flat", "--out", out, "more"}, 2,
                 "unexpected argument 'more'");
  EXPECT_FALSE(fs::exists(out));  // nothing written on a usage error
  const auto help = run({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("Usage: papertrack-sim list"), std::string::npos);
}

// run --robot (docs/services/sim.md): its flags only, a start given or drawn, not both. Each
// mistake is refused before any DDS participant is made.
TEST_F(SimCli, BadRobotCommandLinesAreUsageErrors) {
  expect_failure({"run", "--robot", "--scenario", "flat"}, 2,
                 "--scenario is not an option of run --robot");
  expect_failure({"run", "--robot", "--loop"}, 2, "--loop is not an option of run --robot");
  expect_failure({"run", "--robot", "--seed", "3", "--sheet-x", "0.1"}, 2,
                 "--seed draws the sheet's start");
  expect_failure({"run", "--robot", "--sheet-x", "2"}, 2, "--sheet-x");
  expect_failure({"run", "--robot", "--curl", "400"}, 2, "--curl");
  expect_failure({"run", "--robot", "--robot-id", ""}, 2, "--robot-id needs 1..63 characters");
  expect_failure({"run", "--scenario", "flat", "--sheet-yaw-deg", "10"}, 2,
                 "--sheet-yaw-deg is not an option of run");
  expect_failure({"render", "--scenario", "flat", "--out", (dir_ / "x").string(), "--robot"}, 2,
                 "--robot is not an option of render");
  const auto help = run({"--help"});
  EXPECT_NE(help.out.find("papertrack-sim run --robot"), std::string::npos);
}

TEST_F(SimCli, RuntimeFailuresExitOne) {
  const std::string out = (dir_ / "x").string();
  expect_failure(
      {"render", "--scenario", "flat", "--out", out, "--rig", (dir_ / "absent").string()}, 1,
      "absent");
  expect_failure(
      {"render", "--scenario", "flat", "--out", out, "--layout", (dir_ / "none.json").string()}, 1,
      "none.json: cannot open");
  std::ofstream(dir_ / "bad.json") << "{\"paper_mm\": [";
  expect_failure(
      {"render", "--scenario", "flat", "--out", out, "--layout", (dir_ / "bad.json").string()}, 1,
      "bad.json: ");
  expect_failure({"render", "--scenario", "flat", "--out", "/proc/papertrack_sim_cannot_exist"}, 1,
                 "papertrack_sim_cannot_exist");
}

}  // namespace
}  // namespace papertrack
