// papertrack-calibrate as a user runs it: a calibration sequence rendered by papertrack-sim in, a
// rig folder and the JSON report out, close to the true rig (docs/calibration.md); each bad
// input one line and exit 1, a bad command line exit 2.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "papertrack/geometry/camera_rig.hpp"
#include "support/run_program.hpp"
#include "support/scratch.hpp"

namespace papertrack {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kCalibrate =
    std::string(PAPERTRACK_BINARY_DIR) + "/services/calibrate/papertrack-calibrate";
const std::string kSim = std::string(PAPERTRACK_BINARY_DIR) + "/services/sim/papertrack-sim";

class CalibrateCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::scratch_dir("calibrate_cli"));
    const auto r = testing::run_program(
        kSim, {"calibration", "--frames", "10", "--seed", "2", "--out", seq().string()}, *dir_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path seq() { return *dir_ / "sequence"; }
  static testing::ProgramResult calibrate(const std::vector<std::string>& args) {
    return testing::run_program(kCalibrate, args, *dir_);
  }
  static void expect_failure(const std::vector<std::string>& args, int code,
                             const std::string& part) {
    const auto r = calibrate(args);
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  // A copy of the sequence's first six frames, for breaking (fewer images: a faster test).
  static fs::path copy_of_sequence(const std::string& name) {
    const fs::path copy = *dir_ / name;
    fs::remove_all(copy);
    for (const char* camera : {"cam0", "cam1", "cam2", "cam3", "cam4"}) {
      fs::create_directories(copy / camera);
      for (int k = 0; k < 6; ++k) {
        const std::string file = "00000" + std::to_string(k) + ".png";
        fs::copy_file(seq() / camera / file, copy / camera / file);
      }
    }
    return copy;
  }
  static fs::path* dir_;
};
fs::path* CalibrateCli::dir_ = nullptr;

TEST_F(CalibrateCli, TheJsonReportFollowsTheContractAndTheRigTheTruth) {
  const fs::path out = *dir_ / "calibrated";
  const auto r = calibrate({"--out", out.string(), "--table", "000000", "--json", seq().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  EXPECT_EQ(doc.at("world_frame"), "table (frame " + (seq() / "000000").string() + ")");
  EXPECT_EQ(doc.at("frames"), 11);
  ASSERT_EQ(doc.at("cameras").size(), 5u);
  for (const json& camera : doc["cameras"]) {
    for (const char* key : {"camera_id", "reprojection_rms_px", "reprojection_max_px", "views",
                            "dots", "standard_deviations", "warnings"})
      EXPECT_TRUE(camera.contains(key)) << key;
    EXPECT_LT(camera["reprojection_rms_px"].get<double>(), 0.1);
    EXPECT_GE(camera["views"].get<int>(), 5);
    EXPECT_GT(camera["dots"].get<int>(), 1000);
    const json& sd = camera["standard_deviations"];
    EXPECT_GT(sd.at("fx_px").get<double>(), 0.0);
    EXPECT_EQ(sd.at("position_mm").size(), 3u);
    EXPECT_TRUE(fs::exists(camera.at("coverage_image").get<std::string>()));
  }
  // The rig is readable by every service and close to the truth.
  const geometry::CameraRig got = geometry::load_rig(out);
  const geometry::CameraRig truth = geometry::load_rig(seq() / "rig");
  ASSERT_EQ(got.size(), truth.size());
  for (std::size_t c = 0; c < got.size(); ++c) {
    EXPECT_EQ(got[c].id(), truth[c].id());
    EXPECT_NEAR(got[c].intrinsics().fx / truth[c].intrinsics().fx, 1.0, 0.002);
    EXPECT_LT((got[c].position_world() - truth[c].position_world()).norm(), 1e-3) << got[c].id();
  }
  const json saved = json::parse(std::ifstream(out / "calibration_report.json"));
  EXPECT_EQ(saved.at("cameras").size(), 5u);

  // Once more into the same folder: its own cameras may be overwritten.
  EXPECT_EQ(calibrate({"--out", out.string(), "--table", "000000", seq().string()}).exit_code, 0);
}

TEST_F(CalibrateCli, WithoutATableTheTextReportNamesTheFirstCamerasFrame) {
  const auto r = calibrate({"--out", (*dir_ / "camera_frame").string(), seq().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("world frame: camera cam0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cam4"), std::string::npos) << r.out;
}

TEST_F(CalibrateCli, KnownIntrinsicsAreKept) {
  const fs::path out = *dir_ / "poses_only";
  const auto r = calibrate({"--out", out.string(), "--intrinsics", (seq() / "rig").string(),
                            "--table", "000000", "--json", seq().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const geometry::CameraRig got = geometry::load_rig(out);
  const geometry::CameraRig truth = geometry::load_rig(seq() / "rig");
  for (std::size_t c = 0; c < got.size(); ++c) {
    EXPECT_EQ(got[c].intrinsics().fx, truth[c].intrinsics().fx);
    EXPECT_EQ(got[c].intrinsics().distortion.k1, truth[c].intrinsics().distortion.k1);
    EXPECT_LT((got[c].position_world() - truth[c].position_world()).norm(), 1e-3);
  }
}

TEST_F(CalibrateCli, ABadCommandLineExits2) {
  const std::string out = (*dir_ / "x").string();
  expect_failure({seq().string()}, 2, "--out");
  expect_failure({"--out", out}, 2, "no FRAMES");
  expect_failure({"--out", out, "--bogus", seq().string()}, 2, "--bogus");
  expect_failure({"--out", out, "--fix-distortion", "k4", seq().string()}, 2, "unknown term 'k4'");
}

TEST_F(CalibrateCli, BadInputIsOneLineAndExit1) {
  const std::string out = (*dir_ / "bad").string();
  const fs::path empty = *dir_ / "empty";
  fs::create_directories(empty);
  expect_failure({"--out", out, empty.string()}, 1, "no frames");
  expect_failure({"--out", out, (*dir_ / "missing").string()}, 1, "not a folder");
  expect_failure({"--out", out, "--table", "nosuchframe", seq().string()}, 1,
                 "--table nosuchframe: no frame of that name");

  // A camera that never sees the sheet: blank images.
  const fs::path blind = copy_of_sequence("blind");
  fs::create_directories(blind / "cam5");
  const cv::Mat grey(960, 1280, CV_8UC1, cv::Scalar(90));
  for (const char* frame : {"000000", "000001", "000002"})
    cv::imwrite((blind / "cam5" / (std::string(frame) + ".png")).string(), grey);
  expect_failure({"--out", out, blind.string()}, 1, "camera cam5 never sees the sheet");

  // Mixed sizes: one of cam2's images at half size.
  const fs::path mixed = copy_of_sequence("mixed");
  const fs::path file = mixed / "cam2" / "000004.png";
  cv::Mat small;
  cv::resize(cv::imread(file.string(), cv::IMREAD_GRAYSCALE), small, {640, 480});
  cv::imwrite(file.string(), small);
  expect_failure({"--out", out, mixed.string()}, 1, "camera cam2: images of mixed sizes");

  // Not connected: cam4's images in frames of their own.
  const fs::path apart = copy_of_sequence("apart");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(apart / "cam4"))
    files.push_back(entry.path());
  for (const fs::path& image : files)
    fs::rename(image, image.parent_path() / ("solo" + image.filename().string()));
  expect_failure({"--out", out, apart.string()}, 1, "the rig cannot be connected: cam4");

  // Degenerate: the sheet only ever flat on the table (three placements).
  std::vector<std::string> flat_args = {"--out", out};
  for (const char* seed : {"1", "2", "3"}) {
    const fs::path flat = *dir_ / (std::string("flat") + seed);
    const auto r = testing::run_program(
        kSim, {"render", "--scenario", "flat", "--seed", seed, "--out", flat.string()}, *dir_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    flat_args.push_back(flat.string());
  }
  expect_failure(flat_args, 1, "degenerate poses");
}

}  // namespace
}  // namespace papertrack
