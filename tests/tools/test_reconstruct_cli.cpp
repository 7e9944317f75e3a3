// papertrack-reconstruct as a user runs it: a sequence rendered by papertrack-sim in, the
// state JSON (docs/services/reconstruct.md) out, marker centres at the ground truth's; bad input
// named.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/run_program.hpp"

namespace papertrack {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kReconstruct =
    std::string(PAPERTRACK_BINARY_DIR) + "/services/reconstruct/papertrack-reconstruct";
const std::string kSim = std::string(PAPERTRACK_BINARY_DIR) + "/services/sim/papertrack-sim";

class ReconstructCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sequence_ = new fs::path(testing::scratch_dir("sequence"));
    const auto r = testing::run_program(
        kSim, {"render", "--scenario", "cylinder", "--frames", "3", "--out", sequence_->string()},
        *sequence_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*sequence_);
    delete sequence_;
  }
  static std::string seq(const std::string& sub = "") { return (*sequence_ / sub).string(); }
  static fs::path* sequence_;
};
fs::path* ReconstructCli::sequence_ = nullptr;

json read_json(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

TEST_F(ReconstructCli, EveryModelFollowsTheContractAndTheTruth) {
  const json truth = read_json(seq("gt.json"));
  for (const char* model : {"softmax", "physics", "isometric"}) {
    const auto r = testing::run_program(
        kReconstruct,
        {"--rig", seq("rig"), "--layout", seq("layout.json"), "--model", model, "--json", seq()},
        *sequence_);
    ASSERT_EQ(r.exit_code, 0) << model << ": " << r.err;
    const json doc = json::parse(r.out);
    ASSERT_EQ(doc.at("frames").size(), 3u) << model;
    const json& f = doc["frames"][2];
    EXPECT_EQ(f.at("stale"), false);
    EXPECT_EQ(f.at("face_up"), "front");
    EXPECT_EQ(f.at("model"), model);
    EXPECT_EQ(f.at("surface").at("grid"), json({21, 25}));
    EXPECT_EQ(f["surface"].at("nodes_m").size(), 21u * 25u);
    EXPECT_EQ(f["surface"].at("paper_mm").size(), 21u * 25u);
    // Per node: its support and uncertainty (models::node_confidence); every marker is seen, so
    // the nodes are supported by data or between seen markers, and the uncertainties are finite.
    ASSERT_EQ(f["surface"].at("support").size(), 21u * 25u);
    ASSERT_EQ(f["surface"].at("uncertainty_mm").size(), 21u * 25u);
    int data_nodes = 0;
    for (std::size_t i = 0; i < 21u * 25u; ++i) {
      const std::string support = f["surface"]["support"][i].get<std::string>();
      EXPECT_TRUE(support == "data" || support == "interpolated" || support == "extrapolated");
      data_nodes += support == "data" ? 1 : 0;
      EXPECT_GT(f["surface"]["uncertainty_mm"][i].get<double>(), 0.0);
    }
    EXPECT_GT(data_nodes, 21 * 25 / 2) << model;
    EXPECT_EQ(f.at("frame").at("R").size(), 9u);
    ASSERT_EQ(f.at("markers").size(), 30u);
    // Every marker seen, its centre within 2 mm of the truth's (frame 2 of gt.json).
    double worst_mm = 0;
    for (const json& m : f["markers"]) {
      EXPECT_TRUE(m.at("seen").get<bool>()) << m.at("id");
      EXPECT_EQ(m.at("pose").at("R").size(), 9u);
      for (const json& t : truth["frames"][2]["markers"]) {
        if (t.at("id") != m.at("id")) continue;
        double sq = 0;
        for (int k = 0; k < 3; ++k) {
          const double d = m["center_m"][k].get<double>() - t["center"]["world_m"][k].get<double>();
          sq += d * d;
        }
        worst_mm = std::max(worst_mm, 1e3 * std::sqrt(sq));
      }
    }
    EXPECT_LT(worst_mm, 2.0) << model;
  }
}

TEST_F(ReconstructCli, AnImageSetIsOneFrameAndATextLinePerFrame) {
  const fs::path set = testing::scratch_dir("set");
  for (const auto& entry : fs::directory_iterator(*sequence_))
    if (entry.is_directory() && fs::exists(entry.path() / "000001.png"))
      fs::copy_file(entry.path() / "000001.png", set / (entry.path().filename().string() + ".png"));
  const auto r = testing::run_program(
      kReconstruct, {"--rig", seq("rig"), "--model", "physics", set.string()}, set);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("30 of 30 markers seen by 5 cameras, front face up"), std::string::npos)
      << r.out;
}

TEST_F(ReconstructCli, BadInputIsNamed) {
  const fs::path dir = testing::scratch_dir("bad");
  const auto run = [&](std::vector<std::string> args) {
    return testing::run_program(kReconstruct, args, dir);
  };
  auto r = run({"--model", "physics", seq()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--rig"), std::string::npos) << r.err;
  r = run({"--rig", seq("rig"), "--model", "spline", seq()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--model must be softmax, physics or isometric, got 'spline'"),
            std::string::npos)
      << r.err;
  r = run({"--rig", seq("rig"), "--model", "physics"});
  EXPECT_EQ(r.exit_code, 2);
  r = run({"--rig", seq("rig"), "--model", "physics", (dir / "none").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("none: not a folder"), std::string::npos) << r.err;
  r = run({"--rig", seq("rig"), "--model", "physics", dir.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no image of any camera of the rig"), std::string::npos) << r.err;
  r = run({"--rig", (dir / "norig").string(), "--model", "physics", seq()});
  EXPECT_EQ(r.exit_code, 1);
  // An unreadable image and one of the wrong size: named, the frame goes on without them.
  std::ofstream(dir / "cam0.png") << "not a png";
  fs::copy_file(seq("cam1/000000.png"), dir / "cam1.png");
  fs::copy_file(seq("layout.json"), dir / "cam2.png");  // also not an image
  r = run({"--rig", seq("rig"), "--model", "softmax", dir.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("cam0.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cam2.png"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("by 1 cameras"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace papertrack
