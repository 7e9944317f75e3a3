// The robot interface's shared rules: hand kinematics, the command deadline and the robot's clock.
#include <gtest/gtest.h>

#include "papertrack/robot/command_deadline.hpp"
#include "papertrack/robot/hand_geometry.hpp"
#include "papertrack/robot/robot_clock.hpp"

namespace papertrack::robot {
namespace {

TEST(HandGeometry, FingertipsCloseAlongWristX) {
  const HandGeometry g = HandGeometry::two_finger();
  const auto tips = fingertips_in_wrist_m(g, 0.06);
  ASSERT_EQ(tips.size(), 2u);
  EXPECT_NEAR((tips[1] - tips[0]).norm(), 0.06, 1e-12);
  EXPECT_NEAR(tips[0].z(), -g.finger_length_m, 1e-12);
  // Clamped to the physical range: the rubber tips cannot pass through each other.
  const auto closed = fingertips_in_wrist_m(g, 0.0);
  EXPECT_NEAR((closed[1] - closed[0]).norm(), 2.0 * g.fingertip_radius_m, 1e-12);
}

TEST(HandGeometry, WristForFingertipsPlacesTheGraspCentre) {
  const HandGeometry g = HandGeometry::three_finger();
  const Eigen::Vector3d centre(0.3, -0.1, 0.01);
  const Eigen::Vector3d closing(0.0, 1.0, 0.2);  // not horizontal: projected
  const Eigen::Isometry3d w = wrist_for_fingertips(g, centre, closing);
  EXPECT_NEAR(w.linear().determinant(), 1.0, 1e-12);
  EXPECT_NEAR((w.linear().col(0) - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
  const auto tips = fingertips_in_world_m(g, w, 0.08);
  // Thumb and the fingers' mean sit symmetric about the centre, all at its height.
  const Eigen::Vector3d fingers = 0.5 * (tips[1] + tips[2]);
  EXPECT_NEAR((0.5 * (tips[0] + fingers) - centre).norm(), 0.0, 1e-12);
  for (const auto& t : tips)
    EXPECT_NEAR(t.z(), centre.z(), 1e-12);
  EXPECT_THROW(wrist_for_fingertips(g, centre, Eigen::Vector3d::UnitZ()), std::invalid_argument);
}

TEST(CommandDeadline, ExpiresOnlyAfterTheDeadlineSinceTheNewestCommand) {
  CommandDeadline d(0.3);
  EXPECT_FALSE(d.live(0.0));
  EXPECT_FALSE(d.expired(10.0));  // never commanded: nothing to stop
  d.command_arrived(1.0);
  EXPECT_TRUE(d.live(1.29));
  EXPECT_TRUE(d.expired(1.31));
  d.command_arrived(1.31);
  EXPECT_TRUE(d.live(1.5));
  EXPECT_THROW(CommandDeadline(0.0), std::invalid_argument);
}

TEST(RobotClock, FollowsARobotWhoseClockRunsAtHalfSpeed) {
  RobotClock clock;
  EXPECT_DOUBLE_EQ(clock.now(100.0), 100.0);  // before any state: the caller's clock
  // A simulated world at 0.5x real time: its states' time advances 0.05 s per 0.1 s.
  clock.on_state(100.0, 100.0);
  EXPECT_DOUBLE_EQ(clock.now(100.0), 100.0);
  EXPECT_DOUBLE_EQ(clock.now(100.08), 100.08);  // carried forward between states
  clock.on_state(100.05, 100.1);                // the robot is behind: the clock holds
  EXPECT_DOUBLE_EQ(clock.now(100.1), 100.08);
  EXPECT_DOUBLE_EQ(clock.now(100.13), 100.08);
  EXPECT_NEAR(clock.now(100.14), 100.09, 1e-9);
  // Ten seconds on: the robot's clock shows five, and a capture stamp maps with the offset.
  double t = 100.1;
  for (int i = 0; i < 100; ++i) {
    t += 0.1;
    clock.on_state(100.05 + 0.05 * (i + 1), t);
  }
  EXPECT_NEAR(clock.now(t), 105.05, 1e-9);
  EXPECT_NEAR(clock.offset_s(), t - 105.05, 1e-9);
  EXPECT_NEAR(clock.to_robot(t - 0.03), 105.02, 1e-9);  // a frame 30 ms old is 30 ms old
  // States stop (the robot is lost): the clock runs on, so the controller sees them age.
  EXPECT_NEAR(clock.now(t + 1.0), 106.05, 1e-9);
}

TEST(RobotClock, TheFirstStateMayMoveItBackOnceThenItNeverDecreases) {
  RobotClock clock;
  EXPECT_DOUBLE_EQ(clock.now(1000.0), 1000.0);
  clock.on_state(5.0, 1000.5);  // a robot that counts from its own start
  EXPECT_DOUBLE_EQ(clock.now(1000.5), 5.0);
  clock.on_state(5.0, 1000.6);  // a state repeated late: held, not moved back
  EXPECT_DOUBLE_EQ(clock.now(1000.6), 5.0);
  EXPECT_NEAR(clock.now(1000.7), 5.1, 1e-9);
}

}  // namespace
}  // namespace papertrack::robot
