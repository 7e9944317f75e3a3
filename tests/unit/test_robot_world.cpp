// The simulated robot and its sheet (docs/robot_sim.md), with real Bullet: the sheet at rest, its
// droop, the hands' motion bounds, the command deadline, the table clamp, friction that drags only
// when pressing, and a scripted open-loop pick-up driven by commands alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "papertrack/robot/hand_geometry.hpp"
#include "papertrack/robot_sim/robot_world.hpp"
#include "papertrack/stats/cpu_time.hpp"

namespace papertrack::robot_sim {
namespace {

using robot::HandCommand;
using robot::HandSide;
using robot::RobotCommand;

double lowest_z(const sim::SheetMesh& m) {
  double z = 1e9;
  for (const auto& p : m.nodes_m)
    z = std::min(z, p.z());
  return z;
}
double highest_z(const sim::SheetMesh& m) {
  double z = -1e9;
  for (const auto& p : m.nodes_m)
    z = std::max(z, p.z());
  return z;
}
Eigen::Vector3d centroid(const sim::SheetMesh& m) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : m.nodes_m)
    c += p;
  return c / static_cast<double>(m.nodes_m.size());
}
bool all_finite(const sim::SheetMesh& m) {
  return std::all_of(m.nodes_m.begin(), m.nodes_m.end(),
                     [](const Eigen::Vector3d& p) { return p.allFinite(); });
}

/// A scripted controller: holds the newest command of each hand and re-sends it every 0.1 s,
/// as a live controller would, so that the deadline never fires.
struct Script {
  RobotWorld& world;
  HandCommand left{HandSide::kLeft};
  HandCommand right{HandSide::kRight};
  bool left_on = false;
  bool right_on = false;
  std::uint64_t sequence = 0;
  double step_cpu_s = 0.0;  // CPU time of this thread spent in RobotWorld::step

  void send() {
    RobotCommand c;
    c.sequence_number = ++sequence;
    c.time_s = world.time_s();
    if (left_on) c.hands.push_back(left);
    if (right_on) c.hands.push_back(right);
    world.apply(c, world.time_s());
  }
  /// Runs for duration_s, calling each(world) after every 1/60 s.
  template <typename F>
  void run(double duration_s, F each) {
    const double end = world.time_s() + duration_s;
    double next_send = world.time_s();
    while (world.time_s() < end - 1e-9) {
      if (world.time_s() >= next_send - 1e-9) {
        send();
        next_send += 0.1;
      }
      const double start = stats::thread_cpu_s();
      world.step(1.0 / 60.0);
      step_cpu_s += stats::thread_cpu_s() - start;
      each(world);
    }
  }
  void run(double duration_s) {
    run(duration_s, [](const RobotWorld&) {});
  }
};

HandCommand hand_at(HandSide side, const robot::HandGeometry& g, const Eigen::Vector3d& centre,
                    const Eigen::Vector3d& closing, double opening, double stiffness = 1.0) {
  HandCommand c;
  c.hand = side;
  c.world_T_wrist_target = robot::wrist_for_fingertips(g, centre, closing);
  c.finger_opening_m = opening;
  c.stiffness = stiffness;
  return c;
}

TEST(RobotWorld, SheetAtRestStaysFlatOnTheTable) {
  RobotWorld world;
  const sim::SheetMesh start = world.sheet_mesh();
  EXPECT_EQ(start.cols, 29);
  EXPECT_EQ(start.rows, 41);
  double worst_z = 0.0, worst_drift = 0.0;
  for (int k = 0; k < 50; ++k) {
    world.step(0.1);
    const sim::SheetMesh m = world.sheet_mesh();
    ASSERT_TRUE(all_finite(m));
    for (std::size_t i = 0; i < m.nodes_m.size(); ++i) {
      worst_z = std::max(worst_z, std::abs(m.nodes_m[i].z() - start.nodes_m[i].z()));
      worst_drift = std::max(worst_drift, (m.nodes_m[i] - start.nodes_m[i]).head<2>().norm());
    }
  }
  std::printf("at rest over 5 s: largest height change %.3f mm, largest drift %.3f mm\n",
              worst_z * 1e3, worst_drift * 1e3);
  EXPECT_LT(worst_z, 0.5e-3);
  EXPECT_LT(worst_drift, 0.5e-3);
  EXPECT_GE(lowest_z(world.sheet_mesh()), 0.0);
  // Front up, as placed: the renderer's convention (front normal +z).
  EXPECT_GT(world.sheet_mesh().front_normal(105.0, 148.5).z(), 0.999);
  const sim::WorldState w = world.world_state();
  EXPECT_EQ(w.hands.size(), 2u);
  EXPECT_DOUBLE_EQ(w.time_s, world.time_s());
}

TEST(RobotWorld, CurledStartSettlesWithoutStretching) {
  // The last 60 mm of the long axis rolled up at a 40 mm radius.
  SheetStart start;
  start.bend = sim::GeneratorBend{Eigen::Vector2d(0.0, 237.0), 0.5 * M_PI,
                                  sim::BendProfile({{0.0, 60.0, 1.0 / 40.0}})};
  RobotWorld world({}, start);
  const double initial_height = highest_z(world.sheet_mesh());
  EXPECT_GT(initial_height, 0.02);
  world.step(2.0);
  const sim::SheetMesh m = world.sheet_mesh();
  ASSERT_TRUE(all_finite(m));
  std::printf("curl: %.1f mm high at the start, %.1f mm after 2 s, edge strain %.2f %%\n",
              initial_height * 1e3, highest_z(m) * 1e3, sim::max_edge_strain(m) * 100);
  EXPECT_LT(sim::max_edge_strain(m), 0.02);
  EXPECT_GE(lowest_z(m), 0.0);
  EXPECT_LT(highest_z(m), initial_height + 1e-3);  // it falls, it does not jump
}

TEST(RobotWorld, OverhangingStripDroopsLikePaper) {
  // The sheet's long axis (world y) crosses the table's edge at y = -0.1 m: 100 mm overhang.
  RobotWorldOptions o;
  o.table_half_size_m = 0.5;
  o.sheet.table_friction = 1.0;  // the sheet must not slide off while it settles
  SheetStart start;
  start.placement =
      sim::table_placement(210.0, 297.0, 0.0, -0.5 - 0.1 + 0.1485, 0.0, markers::Face::kFront);
  RobotWorld world(o, start);
  world.step(3.0);
  const sim::SheetMesh m = world.sheet_mesh();
  ASSERT_TRUE(all_finite(m));
  // The free edge (paper y = H, world y = -0.6) at the middle of the sheet.
  const double tip_drop = -m.point_m(105.0, 297.0).z();
  // Small-deflection cantilever under its own weight: drop = L^4 / (8 Lc^3), Lc = (B / w)^(1/3).
  const double overhang = 0.1;
  const double length_scale = std::cbrt(std::pow(overhang, 4) / (8.0 * tip_drop));
  std::printf("100 mm overhang: free edge %.1f mm below the table (length scale %.0f mm)\n",
              tip_drop * 1e3, length_scale * 1e3);
  EXPECT_GT(tip_drop, 0.005);
  // It hangs from the table's edge without sliding off (docs/robot_sim.md: the measured length
  // scale is below paper's 6-9 cm; Bullet's position-based bending links are softer).
  EXPECT_LT(tip_drop, overhang + 0.005);
  EXPECT_GT(length_scale, 0.04);
}

TEST(RobotWorld, HandMovesWithinItsSpeedAndStopsAtTheDeadline) {
  RobotWorld world;
  const robot::RobotState s0 = world.robot_state();
  const Eigen::Vector3d p0 = s0.hands[1].world_T_wrist.translation();
  RobotCommand c;
  c.sequence_number = 7;
  HandCommand hc;
  hc.hand = HandSide::kRight;
  hc.world_T_wrist_target = s0.hands[1].world_T_wrist;
  hc.world_T_wrist_target.translation() += Eigen::Vector3d(0.0, 0.3, 0.0);
  c.hands.push_back(hc);
  world.apply(c, world.time_s());
  world.step(0.2);
  const robot::RobotState s1 = world.robot_state();
  EXPECT_EQ(s1.last_command_sequence, 7u);
  EXPECT_TRUE(s1.hands[1].moving);
  EXPECT_EQ(s1.hands[1].faults, robot::kNoFault);
  const double moved_02 = (s1.hands[1].world_T_wrist.translation() - p0).norm();
  EXPECT_GT(moved_02, 0.005);
  EXPECT_LE(moved_02, 0.1 * 0.2 + 1e-9);  // the default speed bound
  // No further command: it stops once 0.3 s have passed since the command.
  world.step(0.2);
  const robot::RobotState s2 = world.robot_state();
  EXPECT_TRUE(s2.hands[1].faults & robot::kCommandTimeout);
  EXPECT_FALSE(s2.hands[1].moving);
  const Eigen::Vector3d stopped = s2.hands[1].world_T_wrist.translation();
  EXPECT_LT((stopped - p0).norm(), 0.1 * 0.3 + 1e-3);
  world.step(1.0);
  EXPECT_LT((world.robot_state().hands[1].world_T_wrist.translation() - stopped).norm(), 1e-9);
  // The left hand, never commanded, did not move and has no fault.
  EXPECT_EQ(world.robot_state().hands[0].faults, robot::kNoFault);
  // A new command clears the fault and moves it again.
  world.apply(c, world.time_s());
  world.step(0.1);
  EXPECT_EQ(world.robot_state().hands[1].faults, robot::kNoFault);
  EXPECT_GT((world.robot_state().hands[1].world_T_wrist.translation() - stopped).norm(), 1e-3);
}

TEST(RobotWorld, HandsClampAtTheTable) {
  RobotWorld world;
  Script script{world};
  const robot::HandGeometry g = world.options().right_hand;
  // Away from the sheet, fingertips commanded 5 cm into the table.
  script.right = hand_at(HandSide::kRight, g, Eigen::Vector3d(0.3, 0.0, -0.05),
                         Eigen::Vector3d::UnitY(), 0.08);
  script.right_on = true;
  script.run(4.0);
  const robot::HandState h = world.robot_state().hands[1];
  EXPECT_TRUE(h.faults & robot::kCollision);
  const ContactModel& c = world.options().contact;
  for (std::size_t k = 0; k < h.fingertips.size(); ++k) {
    const robot::FingertipState& t = h.fingertips[k];
    EXPECT_GE(t.position_m.z(), g.fingertip_radius_m);
    EXPECT_TRUE(t.in_contact);
    // Pressed as deep as the fingers yield; each side of the hand carries half of the press
    // stiffness (the thumb as much as both fingers), capped.
    const auto on_side = std::count_if(g.fingertips.begin(), g.fingertips.end(),
                                       [&](auto& f) { return f.side == g.fingertips[k].side; });
    const double share =
        static_cast<double>(g.fingertips.size()) / (2.0 * static_cast<double>(on_side));
    EXPECT_NEAR(t.normal_force_n,
                std::min(c.max_press_force_n, share * c.press_stiffness_n_m * c.max_press_depth_m),
                1e-9);
  }
  // Back above the table: no fault.
  script.right =
      hand_at(HandSide::kRight, g, Eigen::Vector3d(0.3, 0.0, 0.05), Eigen::Vector3d::UnitY(), 0.08);
  script.run(2.0);
  EXPECT_FALSE(world.robot_state().hands[1].faults & robot::kCollision);
  EXPECT_FALSE(world.robot_state().hands[1].fingertips[0].in_contact);
}

TEST(RobotWorld, RejectsBadCommandsWithAMessage) {
  RobotWorld world;
  RobotCommand c;
  HandCommand hc;
  hc.stiffness = 1.5;
  c.hands.push_back(hc);
  EXPECT_THROW(world.apply(c, 0.0), std::invalid_argument);
  c.hands[0].stiffness = 1.0;
  c.hands[0].world_T_wrist_target.translation().x() = std::nan("");
  EXPECT_THROW(world.apply(c, 0.0), std::invalid_argument);
  c.hands[0].world_T_wrist_target = Eigen::Isometry3d::Identity();
  c.hands.push_back(c.hands[0]);
  EXPECT_THROW(world.apply(c, 0.0), std::invalid_argument);
  RobotWorldOptions o;
  o.motion.max_speed_m_s = 1.0;  // 1.7 mm per substep: beyond the collision margin
  EXPECT_THROW(RobotWorld{o}, std::invalid_argument);
}

/// A fingertip line of the right hand lowered onto the sheet at `press_m` below the contact
/// height, then slid 4 cm along world x. Returns how far the sheet's centroid moved.
double slide_sheet(double press_m) {
  RobotWorld world;
  Script script{world};
  const robot::HandGeometry g = world.options().right_hand;
  const double contact_z =
      sim::kSheetRestHeight_m + world.options().sheet.margin_m + g.fingertip_radius_m;
  const Eigen::Vector3d at(-0.02, 0.0, contact_z - press_m);
  script.right = hand_at(HandSide::kRight, g, at + Eigen::Vector3d(0, 0, 0.03),
                         Eigen::Vector3d::UnitY(), 0.10);
  script.right_on = true;
  script.run(4.0);
  script.right = hand_at(HandSide::kRight, g, at, Eigen::Vector3d::UnitY(), 0.10);
  script.run(1.0);
  const Eigen::Vector3d before = centroid(world.sheet_mesh());
  script.right.world_T_wrist_target.translation().x() += 0.04;
  script.right.max_speed_m_s = 0.02;
  script.run(3.0);
  EXPECT_TRUE(all_finite(world.sheet_mesh()));
  return (centroid(world.sheet_mesh()) - before).head<2>().norm();
}

TEST(RobotWorld, FingertipsSlidingWithoutPressingDoNotDragTheSheet) {
  const double moved = slide_sheet(0.0);
  std::printf("touching, not pressing: sheet moved %.2f mm under a 40 mm slide\n", moved * 1e3);
  EXPECT_LT(moved, 0.002);
}

TEST(RobotWorld, PressingFingertipsDragTheSheetByFriction) {
  const double moved = slide_sheet(0.003);
  std::printf("pressing 3 mm: sheet moved %.2f mm under a 40 mm slide\n", moved * 1e3);
  EXPECT_GT(moved, 0.02);
}

TEST(RobotWorld, ScriptedPickUpBulgesPinchesAndLifts) {
  RobotWorld world;
  Script script{world};
  const robot::HandGeometry right = world.options().right_hand;
  const robot::HandGeometry left = world.options().left_hand;
  const double contact_z =
      sim::kSheetRestHeight_m + world.options().sheet.margin_m + right.fingertip_radius_m;
  const Eigen::Vector3d across = Eigen::Vector3d::UnitY();  // the sheet's long axis

  // Right hand: fingertips along the long axis over the sheet's centre, lowered, pressed 3 mm.
  script.right =
      hand_at(HandSide::kRight, right, Eigen::Vector3d(0, 0, contact_z + 0.03), across, 0.14);
  script.right_on = true;
  script.run(4.0);
  script.right =
      hand_at(HandSide::kRight, right, Eigen::Vector3d(0, 0, contact_z - 0.003), across, 0.14);
  script.right.max_speed_m_s = 0.02;
  script.run(2.0);
  const robot::RobotState pressed = world.robot_state();  // a range-for over a temporary's
  for (const auto& t : pressed.hands[1].fingertips)       // member would dangle (C++20)
    EXPECT_TRUE(t.in_contact);
  EXPECT_GT(world.sticking_nodes(), 0);

  // Bulge: close the fingers by 50 mm while the wrist rises 1 mm.
  script.right =
      hand_at(HandSide::kRight, right, Eigen::Vector3d(0, 0, contact_z - 0.002), across, 0.09);
  script.right.max_speed_m_s = 0.01;
  double max_slide = 0.0;
  script.run(2.5, [&](const RobotWorld& w) {
    // The sheet under the fingertips stays where it was put: it is bulged, not slid.
    max_slide = std::max(max_slide, std::abs(centroid(w.sheet_mesh()).y()));
  });
  const double bulge = highest_z(world.sheet_mesh());
  std::printf("bulge: %.1f mm high, %d nodes sticking, sheet slid %.1f mm\n", bulge * 1e3,
              world.sticking_nodes(), max_slide * 1e3);
  EXPECT_GT(bulge, 0.02);
  EXPECT_FALSE(world.robot_state().hands[1].holding);  // pushed, not pinched
  EXPECT_LT(max_slide, 0.01);

  // Left hand: pinch the ridge 50 mm from the centre along the short axis.
  const Eigen::Vector3d ridge(-0.05, 0.0, 0.012);
  script.left = hand_at(HandSide::kLeft, left, ridge + Eigen::Vector3d(0, 0, 0.06), across, 0.07);
  script.left_on = true;
  script.run(5.0);
  script.left = hand_at(HandSide::kLeft, left, ridge, across, 0.07);
  script.left.max_speed_m_s = 0.03;
  script.run(2.5);
  script.left.finger_opening_m = 0.0;
  script.run(2.0);
  EXPECT_TRUE(world.robot_state().hands[0].holding);
  std::printf("pinch: %d nodes anchored\n", world.anchored_nodes(HandSide::kLeft));

  // Hand-over: the right hand turns compliant, opens a little and rises.
  script.right.stiffness = 0.2;
  script.right.finger_opening_m = 0.11;
  script.run(1.0);
  script.right.world_T_wrist_target.translation().z() += 0.08;
  script.right.max_speed_m_s = 0.05;
  script.run(2.5);
  EXPECT_TRUE(world.robot_state().hands[0].holding);
  EXPECT_EQ(world.sticking_nodes(HandSide::kRight), 0);

  // Lift with the left hand alone; then hold for 2 s.
  script.left.world_T_wrist_target.translation().z() += 0.42;
  script.left.max_speed_m_s = 0.1;
  script.run(6.0);
  double lowest_during_hold = 1e9;
  script.run(2.0, [&](const RobotWorld& w) {
    lowest_during_hold = std::min(lowest_during_hold, lowest_z(w.sheet_mesh()));
  });
  const double cpu_s = script.step_cpu_s;
  std::printf("lift: lowest point %.1f mm above the table over the 2 s hold; holding %d\n",
              lowest_during_hold * 1e3, world.robot_state().hands[0].holding ? 1 : 0);
  std::printf("cost: %.0f ms of CPU per simulated second (%.1f s simulated)\n",
              1e3 * cpu_s / world.time_s(), world.time_s());
  EXPECT_TRUE(world.robot_state().hands[0].holding);
  EXPECT_GT(lowest_during_hold, 0.10);
  EXPECT_TRUE(all_finite(world.sheet_mesh()));
  EXPECT_LT(cpu_s, world.time_s());  // faster than real time on one core
}

}  // namespace
}  // namespace papertrack::robot_sim
