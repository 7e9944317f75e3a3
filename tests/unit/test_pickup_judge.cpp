// The pick-up's judge (evaluation::PickupJudge): success only after an unbroken hold by the left
// hand alone, high enough, with the model close to the truth; and the oracle's PaperState.
#include <gtest/gtest.h>

#include "papertrack/evaluation/model_error.hpp"
#include "papertrack/evaluation/pickup_judge.hpp"
#include "papertrack/evaluation/true_paper_state.hpp"

namespace papertrack::evaluation {
namespace {

const markers::SheetLayout& layout() {
  static const markers::SheetLayout l = markers::SheetLayout::make({});
  return l;
}

/// A flat A4 sheet hanging in a vertical plane (x = 0), its lowest edge at lowest_m.
sim::SheetMesh hanging_sheet(double lowest_m) {
  sim::SheetMesh mesh;
  mesh.cols = 8;
  mesh.rows = 11;
  for (int j = 0; j < mesh.rows; ++j)
    for (int i = 0; i < mesh.cols; ++i)
      mesh.nodes_m.emplace_back(
          0.0, 0.21 * i / (mesh.cols - 1),
          lowest_m + 0.297 * (1.0 - static_cast<double>(j) / (mesh.rows - 1)));
  return mesh;
}

robot::RobotState robot(bool left_holding, const Eigen::Vector3d& right_tip) {
  robot::RobotState state;
  robot::HandState left, right;
  left.hand = robot::HandSide::kLeft;
  left.holding = left_holding;
  right.hand = robot::HandSide::kRight;
  right.fingertips.resize(3);
  for (auto& tip : right.fingertips)
    tip.position_m = right_tip;
  state.hands = {left, right};
  return state;
}

const Eigen::Vector3d kAway(0.5, 0.5, 0.5);

TEST(PickupJudge, SucceedsOnlyAfterAnUnbrokenHold) {
  PickupJudge judge;
  const sim::SheetMesh sheet = hanging_sheet(0.12);
  const robot::RobotState held = robot(true, kAway), dropped = robot(false, kAway);
  for (int k = 0; k <= 15; ++k)  // 1.5 s held, then a break
    judge.add({0.1 * k, &sheet, &held, nullptr}, layout());
  EXPECT_FALSE(judge.verdict().success);
  EXPECT_NEAR(judge.verdict().best_hold_s, 1.5, 1e-9);
  judge.add({1.6, &sheet, &dropped, nullptr}, layout());
  EXPECT_EQ(judge.verdict().not_held_because, "the left hand does not hold the sheet");
  for (int k = 17; k <= 36; ++k)  // 1.9 s: not yet
    judge.add({0.1 * k, &sheet, &held, nullptr}, layout());
  EXPECT_FALSE(judge.verdict().success);
  judge.add({3.75, &sheet, &held, nullptr}, layout());
  EXPECT_TRUE(judge.verdict().success);
  EXPECT_DOUBLE_EQ(judge.verdict().success_time_s, 3.75);
  EXPECT_EQ(judge.failure_summary(), "");
}

TEST(PickupJudge, RefusesALowSheetAndOneTheRightHandStillTouches) {
  PickupJudge judge;
  const sim::SheetMesh low = hanging_sheet(0.08), high = hanging_sheet(0.12);
  const robot::RobotState held = robot(true, kAway);
  for (int k = 0; k <= 30; ++k)
    judge.add({0.1 * k, &low, &held, nullptr}, layout());
  EXPECT_FALSE(judge.verdict().success);
  EXPECT_NE(judge.verdict().not_held_because.find("lowest point 80 mm"), std::string::npos)
      << judge.verdict().not_held_because;
  // A right fingertip (radius 10 mm) 11 mm from a node touches it.
  const robot::RobotState touching = robot(true, high.nodes_m[20] + Eigen::Vector3d(0.011, 0, 0));
  for (int k = 31; k <= 61; ++k)
    judge.add({0.1 * k, &high, &touching, nullptr}, layout());
  EXPECT_FALSE(judge.verdict().success);
  EXPECT_EQ(judge.verdict().not_held_because, "the right hand still touches the sheet");
  EXPECT_NE(judge.failure_summary().find("held at most 0.0 s"), std::string::npos)
      << judge.failure_summary();
}

TEST(PickupJudge, JudgesTheTrackedModelAgainstTheTruth) {
  const sim::SheetMesh sheet = hanging_sheet(0.12);
  const robot::RobotState held = robot(true, kAway);
  const models::PaperState exact = true_paper_state(sheet, layout(), 0.0);
  models::PaperState off = exact;
  for (auto& node : off.surface.nodes_m)
    node.x() += 0.006;  // 6 mm everywhere
  PickupJudge bad;
  for (int k = 0; k <= 25; ++k)
    bad.add({0.1 * k, &sheet, &held, &off}, layout());
  EXPECT_FALSE(bad.verdict().success);
  EXPECT_NE(bad.verdict().not_held_because.find("model 6.0 mm RMS"), std::string::npos)
      << bad.verdict().not_held_because;
  PickupJudge good;
  for (int k = 0; k <= 25; ++k)
    good.add({0.1 * k, &sheet, &held, &exact}, layout());
  EXPECT_TRUE(good.verdict().success);
  EXPECT_LT(good.verdict().worst_model_rms_mm, 1e-6);
}

TEST(TruePaperState, ReadsTheSurfaceAndMarkersOffTheTruth) {
  const sim::SheetMesh sheet = hanging_sheet(0.2);
  const models::PaperState state = true_paper_state(sheet, layout(), 1.5);
  EXPECT_TRUE(state.initialised);
  EXPECT_FALSE(state.stale);
  EXPECT_DOUBLE_EQ(state.data_time_s, 1.5);
  EXPECT_EQ(state.markers.size(), layout().markers().size());
  const ModelError e = model_error(state, sheet, layout());
  EXPECT_LT(e.surface_rms_mm, 1e-9);
  EXPECT_LT(e.center_max_mm, 1e-9);
  // The sheet hangs in the plane x = 0: its normal is horizontal, along x.
  EXPECT_NEAR(std::abs(state.world_T_sheet.linear().col(2).x()), 1.0, 1e-9);
  PickupJudge judge;
  EXPECT_THROW(judge.add({0.0, nullptr, nullptr, nullptr}, layout()), std::invalid_argument);
}

}  // namespace
}  // namespace papertrack::evaluation
