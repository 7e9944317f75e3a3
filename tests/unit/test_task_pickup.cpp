// The pick-up state machine (common/task/pickup_controller.hpp), driven by scripted PaperState
// and RobotState sequences (support/scripted_pickup.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>

#include "papertrack/robot/hand_geometry.hpp"
#include "papertrack/task/pickup_controller.hpp"
#include "support/paper_states.hpp"
#include "support/scripted_pickup.hpp"

namespace papertrack::task {
namespace {

using robot::HandSide;
using Rig = testing::ScriptedPickup;

TEST(PickupController, PicksTheSheetUpThroughEveryStateInOrder) {
  Rig rig;
  ASSERT_TRUE(rig.run_until("attempt/handover", 40.0))
      << robot::path_string(rig.controller.state());
  const Eigen::Isometry3d pinched = rig.hand(HandSide::kLeft).world_T_wrist;
  ASSERT_TRUE(rig.run_until("succeeded", 40.0)) << robot::path_string(rig.controller.state());
  EXPECT_EQ(rig.leaves(), testing::kPickupPath);
  const robot::TaskState& status = rig.controller.state();
  EXPECT_EQ(status.outcome, robot::TaskOutcome::kSucceeded);
  EXPECT_EQ(status.retries, 0u);
  EXPECT_EQ(status.transitions, testing::kPickupPath.size());
  for (std::size_t i = 1; i < rig.transitions.size(); ++i) {
    const TaskTransition& t = rig.transitions[i];
    EXPECT_FALSE(t.state.reason.empty()) << robot::path_string(t.state);
    EXPECT_EQ(t.from_path, robot::path_string(rig.transitions[i - 1].state));
    EXPECT_NEAR(t.time_in_previous_s, t.state.time_s - rig.transitions[i - 1].state.time_s, 1e-9);
    EXPECT_TRUE(t.state.last_event == "paper" || t.state.last_event == "robot" ||
                t.state.last_event == "tick")
        << t.state.last_event;
  }
  EXPECT_EQ(rig.transitions[0].state.last_event, "start");
  // The guards' timing: still for 0.5 s before approaching; closing takes 2 s; holding 2 s.
  EXPECT_GE(rig.transitions[1].time_in_previous_s, rig.config.still_window_s);
  EXPECT_GE(rig.transitions[4].time_in_previous_s, rig.config.bulge_close_s);
  EXPECT_GE(rig.transitions[11].time_in_previous_s, rig.config.hold_s);
  EXPECT_EQ(rig.transitions[11].state.leaf_state, "succeeded");
  EXPECT_EQ(rig.transitions[4].state.last_event, "robot");  // closed: the hand reported it
  EXPECT_EQ(rig.transitions[5].state.last_event, "paper");  // measured: a Paper3D after the close
  ASSERT_TRUE(rig.controller.bulge().has_value());
  EXPECT_NEAR(rig.controller.bulge()->bulge_height_m, rig.bulge_height_m, 0.003);
  // The pinch closes across the ridge at the edge nearest the left hand, near the ridge top.
  const robot::HandState& left = rig.hand(HandSide::kLeft);
  const Eigen::Vector3d ridge_top_near = testing::sheet_point_m(
      rig.placement, {}, testing::raised_cosine_ridge(148.5, 150.0, 0.03), {210.0, 148.5});
  const Eigen::Vector3d ridge_top_far = testing::sheet_point_m(
      rig.placement, {}, testing::raised_cosine_ridge(148.5, 150.0, 0.03), {0.0, 148.5});
  const Eigen::Vector3d across_sheet = (ridge_top_near - ridge_top_far).normalized();
  EXPECT_NEAR(std::abs(pinched.linear().col(0).dot(across_sheet)), 0.0, 1e-6);
  // Lifted: the pinch at the lift height, carried to where the cameras see it and turned so that
  // the hanging faces face along the configured yaw (the fingers close across them, along wrist
  // x); the right hand open and away.
  EXPECT_NEAR(left.world_T_wrist.translation().z() - rig.config.left_hand.finger_length_m,
              rig.config.lift_height_m, 0.006);
  EXPECT_NEAR(left.world_T_wrist.translation().x(), rig.config.present_x_m, 0.006);
  EXPECT_NEAR(left.world_T_wrist.translation().y(), rig.config.present_y_m, 0.006);
  const Eigen::Vector3d faces(std::cos(rig.config.present_face_yaw_rad),
                              std::sin(rig.config.present_face_yaw_rad), 0.0);
  EXPECT_NEAR(std::abs(left.world_T_wrist.linear().col(0).dot(faces)), 1.0, 1e-6);
  EXPECT_NEAR(left.world_T_wrist.linear().col(2).dot(pinched.linear().col(2)), 1.0, 1e-9);
  EXPECT_TRUE(left.holding);
  EXPECT_GT(rig.hand(HandSide::kRight).finger_opening_m, rig.config.bulge_open_m - 0.005);
}

TEST(PickupController, WithoutPresentingTheLiftIsStraightUp) {
  PickupConfig config;
  config.present_sheet = false;
  Rig rig(config);
  ASSERT_TRUE(rig.run_until("attempt/lift", 40.0)) << robot::path_string(rig.controller.state());
  const Eigen::Isometry3d pinched = rig.hand(HandSide::kLeft).world_T_wrist;
  ASSERT_TRUE(rig.run_until("succeeded", 40.0)) << robot::path_string(rig.controller.state());
  const Eigen::Isometry3d& held = rig.hand(HandSide::kLeft).world_T_wrist;
  EXPECT_NEAR((held.translation() - pinched.translation()).head<2>().norm(), 0.0, 1e-6);
  EXPECT_TRUE(held.linear().isApprox(pinched.linear(), 1e-9));
}

TEST(PickupController, RightHandAlignsWithTheSheetAndSpreadsAlongItsLongAxis) {
  Rig rig;
  ASSERT_TRUE(rig.run_until("bulge/lower", 10.0));
  const robot::HandState& right = rig.hand(HandSide::kRight);
  const Eigen::Vector3d long_axis(std::cos(rig.placement.yaw_rad), std::sin(rig.placement.yaw_rad),
                                  0);
  EXPECT_GT(std::abs(right.world_T_wrist.linear().col(0).dot(long_axis)), 0.9999);
  const auto tips = robot::fingertips_in_world_m(rig.config.right_hand, right.world_T_wrist,
                                                 right.finger_opening_m);
  Eigen::Vector3d centre = 0.5 * (tips[0] + 0.5 * (tips[1] + tips[2]));
  EXPECT_NEAR(centre.x(), rig.placement.centre_m.x(), 0.005);
  EXPECT_NEAR(centre.y(), rig.placement.centre_m.y(), 0.005);
  // Lowering stops when all three fingertips touch; the bulge starts there.
  ASSERT_TRUE(rig.run_until("bulge/close", 5.0));
  for (const auto& f : rig.hand(HandSide::kRight).fingertips)
    EXPECT_TRUE(f.in_contact);
  EXPECT_EQ(rig.last().state.reason, "all 3 right fingertips touch");
}

TEST(PickupController, ClosesTheFingersWhileTheWristRises) {
  Rig rig;
  ASSERT_TRUE(rig.run_until("bulge/close", 10.0));
  // Where the fingertips touched, the command presses them bulge_press_m into the sheet (lying
  // on the table, z = 0); the scripted hand's fingertips stop on the table, as compliant fingers
  // do, and the wrist rises from there while the fingers close.
  const double pressed_z = rig.config.right_hand.fingertip_radius_m - rig.config.bulge_press_m +
                           rig.config.right_hand.finger_length_m;
  ASSERT_FALSE(rig.commands.empty());
  for (const robot::HandCommand& h : rig.commands.back().hands) {
    if (h.hand == HandSide::kRight) {
      EXPECT_NEAR(h.world_T_wrist_target.translation().z(), pressed_z, 1e-6);
    }
  }
  const double on_table_z =
      rig.config.right_hand.fingertip_radius_m + rig.config.right_hand.finger_length_m;
  rig.run_for(1.0);  // half the closing time
  const robot::HandState& right = rig.hand(HandSide::kRight);
  const double opening_half = 0.5 * (rig.config.bulge_open_m + rig.config.bulge_closed_m);
  EXPECT_NEAR(right.finger_opening_m, opening_half, 0.006);
  EXPECT_NEAR(right.world_T_wrist.translation().z() - on_table_z, 0.5 * rig.config.bulge_rise_m,
              0.0005);
}

TEST(PickupController, WaitsUntilTheSheetIsStill) {
  Rig rig;
  rig.script = [](Rig& r) {
    if (r.now < 2.0) r.placement.centre_m.x() = 0.42 + 0.05 * r.now;  // sliding at 5 cm/s
  };
  ASSERT_TRUE(rig.run_until("approach", 10.0));
  // Still: moved at most 3 mm within the 0.5 s window; at 5 cm/s the last 3 mm take 0.06 s.
  EXPECT_GE(rig.now, 2.0 + rig.config.still_window_s - rig.config.still_translation_m / 0.05);
  EXPECT_LT(rig.now, 2.0 + rig.config.still_window_s + 0.15);
}

TEST(PickupController, WaitsWhileThePaperIsStaleOrMissing) {
  Rig rig;
  rig.paper_stale = true;
  rig.run_for(3.0);
  EXPECT_EQ(rig.controller.state().leaf_state, "wait_sheet");
  rig.paper_stale = false;
  ASSERT_TRUE(rig.run_until("approach", 2.0));
}

TEST(PickupController, SheetFaceDownAbortsWithARetreat) {
  Rig rig;
  rig.placement.face_down = true;
  ASSERT_TRUE(rig.run_until("abort", 5.0));
  EXPECT_EQ(rig.controller.state().failure_cause, "sheet face down");
  ASSERT_TRUE(rig.run_until("failed", 10.0));
  EXPECT_EQ(rig.controller.state().outcome, robot::TaskOutcome::kFailed);
  EXPECT_EQ(rig.controller.state().failure_cause, "sheet face down");
  EXPECT_EQ(rig.last().state.reason, "both hands up and open");
  // The retreat: both hands up (>= 0.2 m, 0.1 m above where they were) and open.
  for (HandSide side : {HandSide::kLeft, HandSide::kRight}) {
    const robot::HandState& h = rig.hand(side);
    EXPECT_NEAR(h.world_T_wrist.translation().z(), 0.4, rig.config.reach_tolerance_m + 1e-9);
    EXPECT_NEAR(h.finger_opening_m, rig.geometry(side).max_opening_m,
                rig.config.opening_tolerance_m + 1e-9);
  }
}

TEST(PickupController, NoSheetAtAllTimesOutIntoAbort) {
  PickupConfig config;
  config.wait_sheet_timeout_s = 3.0;
  Rig rig(config);
  rig.paper_on = false;
  ASSERT_TRUE(rig.run_until("abort", 4.0));
  EXPECT_GT(rig.now, 3.0);
  EXPECT_NE(rig.controller.state().failure_cause.find("no tracked still sheet"), std::string::npos);
}

TEST(PickupController, UnreachableTargetRetriesWithItsReason) {
  Rig rig;
  ASSERT_TRUE(rig.run_until("bulge/lower", 10.0));
  rig.hand(HandSide::kRight).faults = robot::kTargetUnreachable;
  ASSERT_TRUE(rig.run_until("recover", 0.5));
  EXPECT_EQ(rig.last().state.reason,
            "right hand's target out of its reach (the driver clamped it) (retry 1 of 3)");
  rig.hand(HandSide::kRight).faults = robot::kNoFault;
  ASSERT_TRUE(rig.run_until("succeeded", 60.0));
  EXPECT_EQ(rig.controller.state().retries, 1u);
}

TEST(PickupController, SheetLostDuringTheAttemptRetriesFromWaiting) {
  Rig rig;
  ASSERT_TRUE(rig.run_until("bulge/lower", 10.0));
  rig.paper_on = false;
  ASSERT_TRUE(rig.run_until("recover", 1.0));
  EXPECT_NE(rig.last().state.reason.find("sheet lost"), std::string::npos)
      << rig.last().state.reason;
  EXPECT_EQ(rig.last().state.retries, 1u);
  EXPECT_EQ(rig.last().state.last_event, "tick");
  // More than the bound, less than twice.
  EXPECT_GT(rig.last().state.time_s - rig.last_data_s, rig.config.stale_after_s);
  rig.paper_on = true;
  ASSERT_TRUE(rig.run_until("wait_sheet", 5.0));
  const auto waiting =
      std::find_if(rig.transitions.rbegin(), rig.transitions.rend(),
                   [](const TaskTransition& t) { return t.state.leaf_state == "wait_sheet"; });
  EXPECT_EQ(waiting->state.reason, "both hands up and open");
  EXPECT_EQ(waiting->from_path, "pickup/recover");
  ASSERT_TRUE(rig.run_until("succeeded", 40.0));
  EXPECT_EQ(rig.controller.state().retries, 1u);
}

TEST(PickupController, BulgeTooSmallRetriesThenAborts) {
  PickupConfig config;
  config.max_retries = 2;
  Rig rig(config);
  rig.bulge_forms = false;
  ASSERT_TRUE(rig.run_until("failed", 80.0)) << robot::path_string(rig.controller.state());
  int too_small = 0;
  for (const TaskTransition& t : rig.transitions)
    if (t.state.reason.find("bulge too small") != std::string::npos) ++too_small;
  EXPECT_EQ(too_small, 3);  // two retries, then the abort
  EXPECT_EQ(rig.controller.state().retries, 2u);
  EXPECT_NE(
      rig.controller.state().failure_cause.find("bulge too small: 0 mm < 15 mm (no retries left)"),
      std::string::npos)
      << rig.controller.state().failure_cause;
}

TEST(PickupController, ASmallBulgeIsMeasuredAsTooSmall) {
  Rig rig;
  rig.bulge_height_m = 0.008;
  ASSERT_TRUE(rig.run_until("recover", 20.0));
  EXPECT_NE(rig.last().state.reason.find("bulge too small: 8 mm < 15 mm"), std::string::npos)
      << rig.last().state.reason;
  EXPECT_EQ(rig.transitions[rig.transitions.size() - 2].state.leaf_state, "measure");
}

TEST(PickupController, PinchSlipRetriesThePinchWhileTheBulgeStands) {
  Rig rig;
  rig.pinch_holds = false;
  ASSERT_TRUE(rig.run_until("pinch/close", 20.0));
  ASSERT_TRUE(rig.run_until("pinch/pregrasp", 3.0));
  EXPECT_NE(rig.last().state.reason.find("pinch slipped: left hand not holding after 2.00 s"),
            std::string::npos)
      << rig.last().state.reason;
  EXPECT_EQ(rig.last().from_path, "pickup/attempt/pinch/close");
  EXPECT_EQ(rig.last().state.retries, 1u);
  // The right hand kept the bulge: still closed.
  EXPECT_LT(rig.hand(HandSide::kRight).finger_opening_m, rig.config.bulge_closed_m + 0.005);
  rig.pinch_holds = true;
  ASSERT_TRUE(rig.run_until("succeeded", 30.0));
}

TEST(PickupController, SheetNotRisingWithTheHandIsASlip) {
  Rig rig;
  rig.sheet_follows = false;
  ASSERT_TRUE(rig.run_until("attempt/lift", 30.0));
  ASSERT_TRUE(rig.run_until("recover", 5.0));
  EXPECT_NE(rig.last().state.reason.find("the tracked sheet rose 0 mm"), std::string::npos)
      << rig.last().state.reason;
  EXPECT_EQ(rig.last().state.last_event, "paper");
}

TEST(PickupController, DroppedWhileHoldingIsASlip) {
  Rig rig;
  ASSERT_TRUE(rig.run_until("attempt/hold", 30.0));
  rig.run_for(0.5);
  rig.pinch_holds = false;
  ASSERT_TRUE(rig.run_until("recover", 0.1));
  // The robot says the hand lost it, or the model shows the sheet fell: whichever comes first.
  EXPECT_NE(rig.last().state.reason.find("while holding"), std::string::npos)
      << rig.last().state.reason;
  EXPECT_EQ(rig.last().from_path, "pickup/attempt/hold");
}

TEST(PickupController, ApproachTimeoutRetries) {
  PickupConfig config;
  config.approach_timeout_s = 1.0;
  Rig rig(config);
  rig.robot_moves = false;
  ASSERT_TRUE(rig.run_until("approach", 5.0));
  ASSERT_TRUE(rig.run_until("recover", 1.1));
  EXPECT_NE(rig.last().state.reason.find("approach timed out after 1.00 s (retry 1 of 3)"),
            std::string::npos)
      << rig.last().state.reason;
  EXPECT_GT(rig.last().time_in_previous_s, 1.0);
  EXPECT_LT(rig.last().time_in_previous_s, 1.02);
}

TEST(PickupController, FingertipsThatNeverAllTouchTimeOut) {
  Rig rig;
  rig.right_tip_blocked = true;
  ASSERT_TRUE(rig.run_until("bulge/lower", 10.0));
  ASSERT_TRUE(rig.run_until("recover", rig.config.lower_timeout_s + 0.1));
  EXPECT_NE(rig.last().state.reason.find("did not all touch within 5.00 s"), std::string::npos)
      << rig.last().state.reason;
  EXPECT_EQ(rig.last().from_path, "pickup/attempt/bulge/lower");
}

// Every state's own failure: reach it, break the world there, see the retry it takes.
TEST(PickupController, EveryStateFailsIntoItsRetry) {
  struct Case {
    const char* state;
    std::function<void(Rig&)> breaks;
    const char* to;
    const char* reason;
  };
  const auto stuck = [](Rig& r) { r.robot_moves = false; };
  const std::vector<Case> cases = {
      {"bulge/close", stuck, "recover", "closing the right hand timed out after 4.00 s"},
      {"bulge/measure", [](Rig& r) { r.paper_stale = true; }, "recover",
       "no fresh Paper3D of the bulge within 0.40 s"},
      {"pinch/pregrasp", stuck, "recover", "pre-grasp timed out after 8.00 s"},
      {"pinch/descend", stuck, "recover", "descent to the grasp timed out after 4.00 s"},
      {"attempt/handover", stuck, "recover", "hand-over timed out after 4.00 s"},
      {"attempt/handover", [](Rig& r) { r.pinch_holds = false; }, "recover",
       "pinch slipped during the hand-over"},
      {"attempt/lift", stuck, "recover", "lift timed out after 12.00 s"},
      {"attempt/lift", [](Rig& r) { r.pinch_holds = false; }, "recover",
       "pinch slipped while lifting"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.state) + " -> " + c.reason);
    Rig rig;
    ASSERT_TRUE(rig.run_until(c.state, 40.0));
    c.breaks(rig);
    ASSERT_TRUE(rig.run_until(c.to, 15.0));  // beyond the longest timeout (the lift's)
    EXPECT_EQ(rig.last().from_path.substr(rig.last().from_path.size() - std::strlen(c.state)),
              c.state);
    EXPECT_EQ(rig.last().state.reason, std::string(c.reason) + " (retry 1 of 3)");
  }
}

TEST(PickupController, RetreatsThatNeverArriveTimeOut) {
  // A retreat before a retry that never arrives aborts; an abort's that never arrives fails.
  PickupConfig config;
  config.approach_timeout_s = 1.0;
  Rig rig(config);
  ASSERT_TRUE(rig.run_until("approach", 5.0));
  rig.robot_moves = false;
  ASSERT_TRUE(rig.run_until("recover", 2.0));
  ASSERT_TRUE(rig.run_until("abort", config.retreat_timeout_s + 0.1));
  EXPECT_EQ(rig.controller.state().failure_cause, "retreat before a retry timed out after 6.00 s");
  ASSERT_TRUE(rig.run_until("failed", config.retreat_timeout_s + 0.1));
  EXPECT_EQ(rig.last().state.reason, "retreat timed out after 6.00 s");
  EXPECT_EQ(rig.controller.state().outcome, robot::TaskOutcome::kFailed);
}

TEST(PickupController, RetriesAreBoundedThenAbortRetreats) {
  PickupConfig config;
  config.max_retries = 3;
  config.approach_timeout_s = 0.5;
  Rig rig(config);
  // The hands reach the retreat poses but never the sheet: every approach times out.
  rig.script = [](Rig& r) { r.robot_moves = r.controller.state().leaf_state != "approach"; };
  ASSERT_TRUE(rig.run_until("failed", 60.0));
  int retries = 0;
  for (const TaskTransition& t : rig.transitions)
    if (robot::path_string(t.state) == "pickup/recover") ++retries;
  EXPECT_EQ(retries, 3);
  EXPECT_EQ(rig.controller.state().retries, 3u);
  EXPECT_NE(rig.controller.state().failure_cause.find("no retries left"), std::string::npos);
  const auto& t = rig.transitions;
  EXPECT_EQ(robot::path_string(t[t.size() - 2].state), "pickup/abort");
  EXPECT_EQ(t[t.size() - 2].from_path, "pickup/attempt/bulge/approach");
}

TEST(PickupController, AHandLeftAtTheSheetRetreatsBeforeTheFirstAttempt) {
  // A controller restarted mid-task: the right hand still rests on the sheet.
  Rig rig;
  robot::HandState& right = rig.hand(HandSide::kRight);
  right.world_T_wrist.translation() =
      Eigen::Vector3d(0.42, 0.02, rig.config.right_hand.finger_length_m + 0.001);
  ASSERT_TRUE(rig.run_until("approach", 20.0)) << robot::path_string(rig.controller.state());
  const std::vector<std::string> expected = {"pickup/wait_sheet", "pickup/recover",
                                             "pickup/wait_sheet", "pickup/attempt/bulge/approach"};
  EXPECT_EQ(rig.leaves(), expected);
  EXPECT_NE(rig.transitions[1].state.reason.find("right hand at the sheet before an attempt"),
            std::string::npos)
      << rig.transitions[1].state.reason;
  EXPECT_EQ(rig.transitions[2].state.reason, "both hands up and open");  // then it approached
  EXPECT_EQ(rig.transitions[2].state.retries, 1u);
}

TEST(PickupController, RobotStateLostAborts) {
  Rig rig;
  ASSERT_TRUE(rig.run_until("bulge/lower", 10.0));
  rig.robot_on = false;
  ASSERT_TRUE(rig.run_until("abort", 1.0));
  EXPECT_EQ(rig.controller.state().failure_cause, "robot state lost");
  EXPECT_GT(rig.now - rig.robot.time_s, rig.config.robot_stale_after_s);
}

TEST(PickupController, ResendsTheCurrentCommandOnTicks) {
  Rig rig;
  rig.robot_moves = false;  // stuck in the approach: the targets do not change
  ASSERT_TRUE(rig.run_until("approach", 5.0));
  rig.commands.clear();
  rig.run_for(1.0);
  // Every 0.1 s, the same targets, sequence numbers one apart.
  ASSERT_GE(rig.commands.size(), 9u);
  ASSERT_LE(rig.commands.size(), 11u);
  for (std::size_t i = 1; i < rig.commands.size(); ++i) {
    const robot::RobotCommand& a = rig.commands[i - 1];
    const robot::RobotCommand& b = rig.commands[i];
    EXPECT_EQ(b.sequence_number, a.sequence_number + 1);
    EXPECT_NEAR(b.time_s - a.time_s, 0.1, 0.011);
    ASSERT_EQ(a.hands.size(), b.hands.size());
    for (std::size_t h = 0; h < a.hands.size(); ++h)
      EXPECT_TRUE(a.hands[h].world_T_wrist_target.isApprox(b.hands[h].world_T_wrist_target));
  }
  // Well within the robot's 0.3 s deadline.
  EXPECT_LT(rig.config.command_period_s, 0.3);
}

TEST(PickupController, BadInputIsAClearError) {
  PickupController controller;
  robot::RobotState one_hand;
  one_hand.hands.resize(1);
  one_hand.hands[0].hand = HandSide::kRight;
  EXPECT_THROW(controller.on_robot(one_hand, 0.0), std::invalid_argument);
  EXPECT_THROW(controller.on_tick(std::nan("")), std::invalid_argument);
  PickupConfig bad;
  bad.stale_after_s = -1.0;
  EXPECT_THROW(PickupController{bad}, std::invalid_argument);
  bad = {};
  bad.close_timeout_s = 1.0;  // shorter than the closing itself
  EXPECT_THROW(PickupController{bad}, std::invalid_argument);
}

TEST(PickupController, TrustedMarkersOnlyIgnoresUnseenOnes) {
  // Through the whole controller: with every marker unseen and only trusted ones allowed, the
  // bulge (from marker centres) cannot be measured.
  PickupConfig config;
  config.bulge_samples = BulgeSamples::kMarkerCentres;
  config.bulge_trusted_only = true;
  config.max_retries = 0;
  Rig rig(config);
  ASSERT_TRUE(rig.run_until("bulge/measure", 20.0));
  // Paper samples from now on: every marker unseen.
  const double end = rig.now + 1.0;
  while (rig.now < end && rig.controller.state().leaf_state == "measure") {
    rig.now += 0.01;
    models::PaperState paper = testing::make_paper_state(rig.placement, rig.shape, rig.now - 0.03);
    for (auto& m : paper.markers)
      m.seen = false;
    rig.controller.on_paper(paper, rig.now);
    rig.collect();
  }
  EXPECT_EQ(rig.controller.state().leaf_state, "abort");
  EXPECT_NE(rig.controller.state().failure_cause.find("bulge not measurable"), std::string::npos);
}

}  // namespace
}  // namespace papertrack::task
