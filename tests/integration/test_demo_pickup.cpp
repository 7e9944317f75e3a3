// `papertrack demo --task pickup` in CI: one short closed-loop run through the real services over
// loopback DDS (papertrack-sim run --robot, five papertrack-capture, papertrack-modeller,
// papertrack-task, all started and stopped by the demo), ended once the controller enters the
// left hand's pinch (--stop-after-state), so that it stays well within the time a loaded 2-core
// machine gives a test; and a shorter one on the pick-up rig (--rig deploy/rig/pickup). DDS
// domains 220 and 221 (no other test uses 220-222).

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/run_program.hpp"
#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using papertrack::testing::run_program;
using papertrack::testing::scratch_dir;

constexpr int kDomain = 220;
constexpr const char* kPinch = "pickup/attempt/pinch/close";

std::string loopback() {
  return std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/dds/loopback.xml";
}

std::vector<std::string> states_of(const nlohmann::json& result) {
  std::vector<std::string> states;
  for (const auto& s : result.at("states"))
    states.push_back(s.at("state").get<std::string>());
  return states;
}

TEST(DemoPickup, ClosedLoopReachesThePinch) {
  const fs::path dir = scratch_dir("demo_pickup");
  const fs::path result_file = dir / "result.json";
  const auto run = run_program(
      PAPERTRACK_PROGRAM,
      {"demo", "--task", "pickup", "--seed", "1", "--model", "physics", "--stop-after-state",
       kPinch, "--duration", "170", "--result", result_file.string(), "--out",
       (dir / "out").string(), "--domain", std::to_string(kDomain), "--config", loopback()},
      dir);
  SCOPED_TRACE(run.out + run.err);
  ASSERT_EQ(run.exit_code, 0);
  // One final line, the last.
  EXPECT_NE(run.out.find("pickup: reached " + std::string(kPinch) + " in "), std::string::npos);
  EXPECT_NE(run.out.find("(seed 1, model physics)\n"), std::string::npos);

  std::ifstream in(result_file);
  ASSERT_TRUE(in) << result_file;
  const nlohmann::json result = nlohmann::json::parse(in);
  for (const char* key : {"seed", "model", "success", "time_to_success_s", "cause", "final_state",
                          "retries", "attempts", "wall_s", "best_hold_s", "worst_model_rms_mm"})
    EXPECT_TRUE(result.contains(key)) << key;
  EXPECT_EQ(result.at("seed"), 1);
  EXPECT_EQ(result.at("model"), "physics");
  EXPECT_TRUE(result.at("success").get<bool>());
  EXPECT_EQ(result.at("final_state"), kPinch);
  EXPECT_GT(result.at("time_to_success_s").get<double>(), 0.0);
  EXPECT_GE(result.at("attempts").get<int>(), 1);

  // The controller went through the bulge to the pinch, in order, as its TaskState said.
  const std::vector<std::string> states = states_of(result);
  const std::vector<std::string> expected = {"pickup/wait_sheet",
                                             "pickup/attempt/bulge/approach",
                                             "pickup/attempt/bulge/lower",
                                             "pickup/attempt/bulge/close",
                                             "pickup/attempt/pinch/pregrasp",
                                             "pickup/attempt/pinch/descend",
                                             kPinch};
  std::size_t next = 0;
  for (const std::string& s : states)
    if (next < expected.size() && s == expected[next]) ++next;
  EXPECT_EQ(next, expected.size()) << "states: " << result.at("states").dump();
  EXPECT_EQ(states.back(), kPinch);

  // The pictures of the run.
  EXPECT_TRUE(fs::is_regular_file(dir / "out" / "pickup_filmstrip.png"));
  EXPECT_TRUE(fs::is_regular_file(dir / "out" / "pickup_timeline.png"));
}

// --rig reaches the world and every capture: on the pick-up rig (deploy/rig/pickup, cameras
// aimed at the space above the table) the flat sheet is still tracked well enough to bulge it.
TEST(DemoPickup, OnThePickupRigTheRightHandBulgesTheSheet) {
  const fs::path dir = scratch_dir("demo_pickup_rig");
  const fs::path result_file = dir / "result.json";
  constexpr const char* kClose = "pickup/attempt/bulge/close";
  const auto run =
      run_program(PAPERTRACK_PROGRAM,
                  {"demo", "--task", "pickup", "--seed", "2", "--rig",
                   std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/rig/pickup", "--stop-after-state",
                   kClose, "--duration", "120", "--result", result_file.string(), "--out",
                   (dir / "out").string(), "--domain", "221", "--config", loopback()},
                  dir);
  SCOPED_TRACE(run.out + run.err);
  ASSERT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("pickup: reached " + std::string(kClose) + " in "), std::string::npos);
  std::ifstream in(result_file);
  ASSERT_TRUE(in) << result_file;
  const nlohmann::json result = nlohmann::json::parse(in);
  EXPECT_EQ(result.at("final_state"), kClose);
  // Every capture filmed and published with the pick-up rig's calibration (its log's first line
  // names it), and the model tracked the flat sheet to within 5 mm RMS by the last status line.
  for (const char* camera : {"cam0", "cam1", "cam2", "cam3", "cam4"}) {
    std::ifstream log(dir / "out" / "logs" / ("capture-" + std::string(camera) + ".log"));
    std::string first_line;
    ASSERT_TRUE(std::getline(log, first_line)) << camera;
    EXPECT_NE(first_line.find("calibration of " + std::string(PAPERTRACK_SOURCE_DIR) +
                              "/deploy/rig/pickup"),
              std::string::npos)
        << first_line;
  }
  const std::size_t rms_at = run.out.rfind(" mm RMS |");
  ASSERT_NE(rms_at, std::string::npos);
  const std::size_t number_at = run.out.rfind(' ', rms_at - 1) + 1;
  EXPECT_LT(std::stod(run.out.substr(number_at, rms_at - number_at)), 5.0);
}

TEST(DemoPickup, BadFlagsAreUsageErrors) {
  const fs::path dir = scratch_dir("demo_pickup_flags");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"demo", "--task", "juggle"},
        std::vector<std::string>{"demo", "--task", "pickup", "--scenario", "flat"},
        std::vector<std::string>{"demo", "--result", (dir / "r.json").string()},
        std::vector<std::string>{"demo", "--task", "pickup", "--rig", ""}}) {
    const auto run = run_program(PAPERTRACK_PROGRAM, args, dir);
    EXPECT_EQ(run.exit_code, 2) << args[1] << " " << args[2];
    EXPECT_NE(run.err.find("papertrack:"), std::string::npos) << run.err;
  }
  // A rig folder that is not there: one line naming it, before any service starts.
  const auto run = run_program(
      PAPERTRACK_PROGRAM, {"demo", "--task", "pickup", "--rig", (dir / "no_rig").string()}, dir);
  EXPECT_EQ(run.exit_code, 1) << run.err;
  EXPECT_NE(run.err.find("no_rig"), std::string::npos) << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
}

}  // namespace
