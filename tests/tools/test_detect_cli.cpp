// papertrack-detect as a user runs it: its JSON contract (docs/services/detect.md), and bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/image_effects.hpp"
#include "papertrack/sim/planar_render.hpp"
#include "papertrack/sim/planar_view.hpp"
#include "support/run_program.hpp"

namespace papertrack {
namespace {

const std::string kDetect =
    std::string(PAPERTRACK_BINARY_DIR) + "/services/detect/papertrack-detect";

class DetectCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::scratch_dir("detect_cli");
    const sim::PinholeCamera camera;
    sim::SheetView view;
    view.in_plane_deg = 25;
    view.tilt_deg = 30;
    view = sim::with_min_marker_height(camera, view, layout_, 60);
    h_ = sim::homography_for_view(camera, view, layout_.spec());
    cv::Mat f = sim::render_planar_f32(sim::pattern_of(layout_), view.face, h_);
    sim::ImageEffects effects;
    effects.blur_sigma_px = 0.5;
    effects.noise_sigma_grey = 2.0;
    effects.noise_seed = 7;
    sim::apply_effects(f, effects);
    grey_ = sim::to_grey8(f);
    truth_ = sim::ground_truth(layout_, h_, camera.image_size);
    cv::imwrite(path("good.png"), grey_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  const sim::PlanarMarkerTruth* truth_of(int id) const {
    for (const auto& t : truth_)
      if (t.id == id) return &t;
    return nullptr;
  }

  std::filesystem::path dir_;
  markers::SheetLayout layout_ = markers::SheetLayout::make({});
  cv::Matx33d h_;
  cv::Mat grey_;
  std::vector<sim::PlanarMarkerTruth> truth_;
};

TEST_F(DetectCli, JsonDocumentFollowsTheContract) {
  const auto r = testing::run_program(kDetect, {"--json", "--repeat", "3", path("good.png")}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc.at("images").size(), 1u);
  const auto& im = doc["images"][0];
  EXPECT_EQ(im.at("path"), path("good.png"));
  EXPECT_EQ(im.at("width"), 1280);
  EXPECT_EQ(im.at("height"), 960);
  EXPECT_TRUE(im.at("error").is_null());
  ASSERT_EQ(im.at("markers").size(), 30u);
  EXPECT_GT(im.at("timing_ms").at("total").get<double>(), 0.0);
  for (const char* stage : {"threshold", "median", "regions", "identify"})
    EXPECT_TRUE(im["timing_ms"].contains(stage)) << stage;
  double worst_px = 0;
  for (const auto& m : im["markers"]) {
    const int id = m.at("id");
    const sim::PlanarMarkerTruth* t = truth_of(id);
    ASSERT_NE(t, nullptr) << "id " << id << " is not on the sheet";
    ASSERT_EQ(m.at("code").size(), 4u);
    EXPECT_EQ(m.at("face"), "front");
    EXPECT_EQ(m.at("bars").size(), 4u);
    EXPECT_GE(m.at("quality").get<double>(), 0.0);
    EXPECT_LE(m.at("quality").get<double>(), 1.0);
    EXPECT_NEAR(m["center"][0].get<double>(), t->center_px.x, 0.3);
    EXPECT_NEAR(m["center"][1].get<double>(), t->center_px.y, 0.3);
    ASSERT_EQ(m.at("dots").size(), t->dots.size());
    for (const auto& d : m["dots"]) {
      const int bar = d.at("bar"), index = d.at("index");
      bool matched = false;
      for (const auto& td : t->dots)
        if (td.bar == bar && td.index == index) {
          matched = true;
          worst_px = std::max(worst_px, std::hypot(d["center"][0].get<double>() - td.center_px.x,
                                                   d["center"][1].get<double>() - td.center_px.y));
        }
      EXPECT_TRUE(matched) << "dot " << bar << "." << index << " of " << id;
    }
  }
  EXPECT_LT(worst_px, 0.5);
}

TEST_F(DetectCli, BadImagesAreReportedAndTheOthersStillProcessed) {
  // Colour and 16-bit versions of the good frame are converted and read like it.
  cv::Mat colour, deep;
  cv::cvtColor(grey_, colour, cv::COLOR_GRAY2BGR);
  grey_.convertTo(deep, CV_16U, 257.0);
  cv::imwrite(path("colour.png"), colour);
  cv::imwrite(path("deep.png"), deep);
  cv::imwrite(path("tiny.png"), cv::Mat(1, 1, CV_8U, cv::Scalar(9)));
  std::ofstream(path("empty.png")).close();
  std::ofstream(path("text.png")) << "not an image\n";
  {
    std::ifstream in(path("good.png"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(path("truncated.png"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  const std::vector<std::string> files = {"good.png",    "empty.png", "colour.png",    "text.png",
                                          "missing.png", "deep.png",  "truncated.png", "tiny.png"};
  std::vector<std::string> args = {"--json"};
  for (const auto& f : files)
    args.push_back(path(f));
  const auto r = testing::run_program(kDetect, args, dir_);
  EXPECT_EQ(r.exit_code, 1);
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc.at("images").size(), files.size());
  std::size_t error_lines = 0;
  for (char c : r.err)
    error_lines += c == '\n';
  EXPECT_EQ(error_lines, 5u) << r.err;  // one line for each bad image, nothing else
  for (std::size_t k = 0; k < files.size(); ++k) {
    const auto& im = doc["images"][k];
    EXPECT_EQ(im.at("path"), path(files[k]));
    const bool good = files[k] == "good.png" || files[k] == "colour.png" || files[k] == "deep.png";
    if (good) {
      EXPECT_TRUE(im.at("error").is_null()) << files[k];
      EXPECT_EQ(im.at("markers").size(), 30u) << files[k];
    } else {
      EXPECT_TRUE(im.at("error").is_string()) << files[k];
      EXPECT_TRUE(im.at("markers").empty()) << files[k];
      EXPECT_NE(r.err.find(std::string(path(files[k])).append(": ")), std::string::npos)
          << files[k];
    }
  }
}

// JPEG camera folders: files of two encoders (OpenCV's libjpeg-turbo through imwrite, and the
// cjpeg and jpegtran programs), baseline and progressive, several qualities, restart markers,
// are read and their markers found; a cut-off JPEG is refused like a cut-off PNG.
TEST_F(DetectCli, JpegFilesOfSeveralEncodersAreRead) {
  std::vector<std::string> files;
  const std::vector<std::pair<std::string, std::vector<int>>> opencv_forms = {
      {"cv_q75.jpg", {cv::IMWRITE_JPEG_QUALITY, 75}},
      {"cv_q95.jpg", {cv::IMWRITE_JPEG_QUALITY, 95}},
      {"cv_progressive.jpg", {cv::IMWRITE_JPEG_QUALITY, 90, cv::IMWRITE_JPEG_PROGRESSIVE, 1}},
      {"cv_restart.jpg", {cv::IMWRITE_JPEG_RST_INTERVAL, 4, cv::IMWRITE_JPEG_OPTIMIZE, 1}},
  };
  for (const auto& [name, params] : opencv_forms) {
    ASSERT_TRUE(cv::imwrite(path(name), grey_, params));
    files.push_back(name);
  }
  cv::Mat colour;
  cv::cvtColor(grey_, colour, cv::COLOR_GRAY2BGR);
  ASSERT_TRUE(cv::imwrite(path("cv_colour.jpg"), colour, {cv::IMWRITE_JPEG_QUALITY, 90}));
  files.push_back("cv_colour.jpg");
  ASSERT_TRUE(cv::imwrite(path("good.pgm"), grey_));
  const std::vector<std::pair<std::string, std::vector<std::string>>> cjpeg_forms = {
      {"cjpeg_q85.jpg", {"-quality", "85"}},
      {"cjpeg_progressive.jpg", {"-quality", "90", "-progressive"}},
      {"cjpeg_restart.jpg", {"-quality", "90", "-optimize", "-restart", "1"}},
  };
  for (const auto& [name, flags] : cjpeg_forms) {
    std::vector<std::string> args = flags;
    args.insert(args.end(), {"-outfile", path(name), path("good.pgm")});
    const auto r = testing::run_program("/usr/bin/cjpeg", args, dir_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    files.push_back(name);
  }
  const auto t = testing::run_program(
      "/usr/bin/jpegtran", {"-progressive", "-outfile", path("jpegtran.jpg"), path("cv_q95.jpg")},
      dir_);
  ASSERT_EQ(t.exit_code, 0) << t.err;
  files.push_back("jpegtran.jpg");
  {
    std::ifstream in(path("cv_q95.jpg"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(path("truncated.jpg"), std::ios::binary) << bytes.substr(0, bytes.size() * 3 / 4);
  }
  std::vector<std::string> args = {"--json"};
  for (const auto& f : files)
    args.push_back(path(f));
  args.push_back(path("truncated.jpg"));
  const auto r = testing::run_program(kDetect, args, dir_);
  EXPECT_EQ(r.exit_code, 1);  // the truncated one
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc.at("images").size(), files.size() + 1);
  for (std::size_t k = 0; k < files.size(); ++k) {
    const auto& im = doc["images"][k];
    ASSERT_TRUE(im.at("error").is_null()) << files[k] << ": " << im.at("error");
    EXPECT_EQ(im.at("markers").size(), 30u) << files[k];
    double worst_px = 0;
    for (const auto& m : im["markers"]) {
      const sim::PlanarMarkerTruth* truth = truth_of(m.at("id"));
      ASSERT_NE(truth, nullptr) << files[k];
      worst_px = std::max(worst_px, std::hypot(m["center"][0].get<double>() - truth->center_px.x,
                                               m["center"][1].get<double>() - truth->center_px.y));
    }
    EXPECT_LT(worst_px, 0.5) << files[k];
  }
  const auto& cut = doc["images"][files.size()];
  ASSERT_TRUE(cut.at("error").is_string());
  EXPECT_NE(cut["error"].get<std::string>().find("truncated"), std::string::npos);
}

TEST_F(DetectCli, OverlaysAreWritten) {
  const auto r = testing::run_program(
      kDetect, {"--overlay", path("ov.png"), path("good.png"), path("good.png")}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"ov-0.png", "ov-1.png"}) {
    const cv::Mat ov = cv::imread(path(name), cv::IMREAD_COLOR);
    ASSERT_FALSE(ov.empty()) << name;
    EXPECT_EQ(ov.size(), grey_.size());
    cv::Mat diff;
    cv::Mat colour;
    cv::cvtColor(grey_, colour, cv::COLOR_GRAY2BGR);
    cv::absdiff(ov, colour, diff);
    EXPECT_GT(cv::countNonZero(diff.reshape(1)), 1000) << "nothing drawn";
  }
  EXPECT_NE(r.out.find("30 markers"), std::string::npos) << r.out;
}

TEST_F(DetectCli, CommandLineMistakes) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{},
                                               {"--bogus", path("good.png")},
                                               {"--repeat", "0", path("good.png")},
                                               {"--radius", "x", path("good.png")},
                                               {"--offset", "999", path("good.png")}}) {
    const auto r = testing::run_program(kDetect, args, dir_);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("papertrack-detect: ", 0), 0u) << r.err;
  }
}

}  // namespace
}  // namespace papertrack
