// The world's scenarios: registry, isometry, the table, normals, determinism, time, hands.
#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <stdexcept>

#include "papertrack/sim/hands.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/sheet_shapes.hpp"

namespace papertrack::sim {
namespace {

// Sample times: the start only for a static scenario; start, quarters, end and beyond for a timed.
std::vector<double> sample_times(const Scenario& s) {
  const double d = s.duration_s();
  if (d == 0) return {0.0};
  return {0.0, 0.25 * d, 0.5 * d, 0.75 * d, d};
}

bool all_finite(const SheetMesh& mesh) {
  for (const auto& p : mesh.nodes_m) {
    if (!p.allFinite()) return false;
  }
  return true;
}

TEST(ScenarioRegistry, NamesAndDescriptions) {
  const auto names = scenario_names();
  ASSERT_EQ(names.size(), 10u);
  for (const std::string& name : names) {
    EXPECT_FALSE(scenario_description(name).empty());
    const auto s = make_scenario(name, 1);
    EXPECT_EQ(s->name(), name);
    EXPECT_GE(s->duration_s(), 0.0);
  }
  EXPECT_EQ(make_scenario("flat", 1)->duration_s(), 0.0);
  EXPECT_GT(make_scenario("pickup", 1)->duration_s(), 0.0);
}

TEST(ScenarioRegistry, UnknownNameAndBadOptionsThrow) {
  try {
    make_scenario("origami", 1);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("origami"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("corner_curl"), std::string::npos);
  }
  EXPECT_THROW(scenario_description("nope"), std::invalid_argument);
  ScenarioOptions bad;
  bad.paper_width_mm = 0;
  EXPECT_THROW(make_scenario("flat", 1, bad), std::invalid_argument);
  bad = {};
  bad.node_spacing_mm = -1;
  EXPECT_THROW(make_scenario("flat", 1, bad), std::invalid_argument);
  bad = {};
  bad.workspace.x_max_m = bad.workspace.x_min_m;
  EXPECT_THROW(make_scenario("flat", 1, bad), std::invalid_argument);
  EXPECT_THROW(make_scenario("flat", 1)->at(std::nan("")), std::invalid_argument);
}

// Every scenario, several seeds and times: edges within 0.5 %, nothing below the table, a mesh
// of the right size; the worst strain is printed for docs/sim.md.
TEST(Scenarios, NearIsometricAndAboveTheTable) {
  std::cout << "scenario      nodes      max edge strain  lowest z (mm)\n";
  for (const std::string& name : scenario_names()) {
    double worst = 0, lowest = 1e9;
    int cols = 0, rows = 0;
    for (std::uint32_t seed = 1; seed <= 8; ++seed) {
      const auto s = make_scenario(name, seed);
      for (double t : sample_times(*s)) {
        const WorldState w = s->at(t);
        SCOPED_TRACE(name + " seed " + std::to_string(seed) + " t " + std::to_string(t));
        ASSERT_TRUE(all_finite(w.sheet));
        EXPECT_EQ(w.sheet.width_mm, 210.0);
        EXPECT_EQ(w.sheet.height_mm, 297.0);
        EXPECT_LE(max_edge_strain(w.sheet), 0.005);
        EXPECT_GE(lowest_z_m(w.sheet), 0.0);
        worst = std::max(worst, max_edge_strain(w.sheet));
        lowest = std::min(lowest, lowest_z_m(w.sheet));
        cols = w.sheet.cols;
        rows = w.sheet.rows;
      }
    }
    std::cout << std::left << std::setw(13) << name << " " << cols << "x" << rows << "   "
              << std::setprecision(3) << 100 * worst << " %         " << 1e3 * lowest << "\n";
  }
}

TEST(Scenarios, DefaultSpacingIsAtMostFourMillimetres) {
  const WorldState flat = make_scenario("flat", 3)->at(0);
  EXPECT_EQ(flat.sheet.cols, 54);  // 210 / 53 = 3.96 mm
  EXPECT_EQ(flat.sheet.rows, 76);  // 297 / 75 = 3.96 mm
  const WorldState crease = make_scenario("crease", 3)->at(0);
  EXPECT_EQ(crease.sheet.cols, 141);  // 1.5 mm
  ScenarioOptions o;
  o.node_spacing_mm = 10;
  const WorldState coarse = make_scenario("cylinder", 3, o)->at(0);
  EXPECT_EQ(coarse.sheet.cols, 22);
  EXPECT_EQ(coarse.sheet.rows, 31);
}

// The bilinear surface of the default mesh against a mesh four times finer (16 times smaller
// interpolation error) of the same
// scenario (the random draws do not depend on the spacing): within 0.1 mm everywhere.
TEST(Scenarios, BilinearInterpolationErrorBelowATenthOfAMillimetre) {
  std::cout << "scenario      max |default - 4x finer| (mm)\n";
  for (const std::string& name : scenario_names()) {
    double worst = 0;
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
      const auto coarse = make_scenario(name, seed);
      const double spacing = name == "crease" ? 1.5 : 4.0;
      ScenarioOptions fine_options;
      fine_options.node_spacing_mm = spacing / 4;
      const auto fine = make_scenario(name, seed, fine_options);
      for (double t : sample_times(*coarse)) {
        const SheetMesh a = coarse->at(t).sheet, b = fine->at(t).sheet;
        for (double y = 0.3; y < 297; y += 1.7) {
          for (double x = 0.2; x < 210; x += 1.3) {
            worst = std::max(worst, (a.point_m(x, y) - b.point_m(x, y)).norm());
          }
        }
      }
    }
    std::cout << std::left << std::setw(13) << name << " " << std::setprecision(3) << 1e3 * worst
              << "\n";
    EXPECT_LT(worst, 0.1e-3) << name;
  }
}

TEST(Scenarios, FrontNormalPointsUpForFrontUpAndDownWhenFlipped) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const SheetMesh front = make_scenario("flat", seed)->at(0).sheet;
    const SheetMesh back = make_scenario("flipped", seed)->at(0).sheet;
    for (double x : {1.0, 100.0, 209.0}) {
      for (double y : {1.0, 150.0, 296.0}) {
        EXPECT_GT(front.front_normal(x, y).z(), 1 - 1e-12);
        EXPECT_LT(back.front_normal(x, y).z(), -1 + 1e-12);
        EXPECT_NEAR(front.point_m(x, y).z(), kSheetRestHeight_m, 1e-12);
      }
    }
  }
}

// A bent sheet's normal is perpendicular to the surface (finite differences) and on the
// front's side of the flat reference, for the shapes that bend towards the front.
TEST(Scenarios, FrontNormalIsPerpendicularToTheBentSurface) {
  for (const char* name : {"cylinder", "corner_curl", "s_bend", "hanging", "pickup"}) {
    const auto s = make_scenario(name, 7);
    const SheetMesh m = s->at(0.5 * s->duration_s()).sheet;
    for (double y = 10; y < 297; y += 37) {
      for (double x = 10; x < 210; x += 29) {
        const Eigen::Vector3d n = m.front_normal(x, y);
        const Eigen::Vector3d dx = m.point_m(x + 0.5, y) - m.point_m(x - 0.5, y);
        const Eigen::Vector3d dy = m.point_m(x, y + 0.5) - m.point_m(x, y - 0.5);
        EXPECT_NEAR(n.norm(), 1.0, 1e-9);
        EXPECT_LT(std::abs(n.dot(dx.normalized())), 0.02) << name;
        EXPECT_LT(std::abs(n.dot(dy.normalized())), 0.02) << name;
        EXPECT_LT(n.dot(dx.cross(dy)), 0) << name;  // opposite to paper z = x cross y
      }
    }
  }
}

TEST(Scenarios, DeterministicForASeedAndDifferentAcrossSeeds) {
  for (const std::string& name : scenario_names()) {
    const auto a = make_scenario(name, 42), b = make_scenario(name, 42),
               c = make_scenario(name, 43);
    const double t = 0.6 * a->duration_s();
    const WorldState wa = a->at(t), wb = b->at(t), wc = c->at(t);
    EXPECT_EQ(wa.sheet.nodes_m, wb.sheet.nodes_m) << name;
    EXPECT_NE(wa.sheet.nodes_m, wc.sheet.nodes_m) << name;
  }
}

TEST(Scenarios, TimeIsClampedAndMotionIsContinuous) {
  for (const std::string& name : scenario_names()) {
    const auto s = make_scenario(name, 5);
    const double d = s->duration_s();
    EXPECT_EQ(s->at(-1).sheet.nodes_m, s->at(0).sheet.nodes_m) << name;
    EXPECT_EQ(s->at(d + 3).sheet.nodes_m, s->at(d).sheet.nodes_m) << name;
    EXPECT_EQ(s->at(2.5).time_s, 2.5);
    if (d == 0) continue;
    // 10 ms steps: no node jumps more than 1.5 cm (a pick-up is the fastest motion).
    double fastest = 0;
    for (double t = 0; t < d; t += 0.01) {
      const SheetMesh a = s->at(t).sheet, b = s->at(t + 0.01).sheet;
      for (std::size_t k = 0; k < a.nodes_m.size(); ++k) {
        fastest = std::max(fastest, (a.nodes_m[k] - b.nodes_m[k]).norm());
      }
    }
    EXPECT_LT(fastest, 0.015) << name;
    EXPECT_GT(fastest, 0.0) << name;
  }
}

TEST(Scenarios, TimedScenariosDoWhatTheySay) {
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    // A bend that grows: flat at the start, edges rising as it goes.
    const auto grow = make_scenario("bend_grow", seed);
    const double d = grow->duration_s();
    auto highest = [](const SheetMesh& m) {
      double z = 0;
      for (const auto& p : m.nodes_m)
        z = std::max(z, p.z());
      return z;
    };
    EXPECT_NEAR(highest(grow->at(0).sheet), kSheetRestHeight_m, 1e-12);
    EXPECT_GT(highest(grow->at(0.5 * d).sheet), highest(grow->at(0.25 * d).sheet));
    EXPECT_GT(highest(grow->at(d).sheet), 0.02);
    // Pick-up: flat, then held up by one edge, then off the table altogether.
    const auto pick = make_scenario("pickup", seed);
    EXPECT_NEAR(highest(pick->at(0).sheet), kSheetRestHeight_m, 1e-12);
    EXPECT_GT(highest(pick->at(4.0).sheet), 0.2);
    EXPECT_NEAR(lowest_z_m(pick->at(4.0).sheet), kSheetRestHeight_m, 1e-9);
    EXPECT_GT(lowest_z_m(pick->at(pick->duration_s()).sheet), 0.07);
    // Slide: flat all the way, the centre moving across the table.
    const auto slide = make_scenario("slide", seed);
    const SheetMesh s0 = slide->at(0).sheet, s1 = slide->at(slide->duration_s()).sheet;
    EXPECT_GT((s0.point_m(105, 148.5) - s1.point_m(105, 148.5)).norm(), 0.15);
    EXPECT_NEAR(highest(slide->at(1.3).sheet), kSheetRestHeight_m, 1e-12);
  }
}

// Sheets at rest lie inside the workspace.
TEST(Scenarios, RestingSheetsStayInTheWorkspace) {
  const geometry::Workspace ws = ScenarioOptions{}.workspace;
  for (const std::string& name : scenario_names()) {
    for (std::uint32_t seed = 1; seed <= 6; ++seed) {
      const auto s = make_scenario(name, seed);
      for (double t : sample_times(*s)) {
        for (const auto& p : s->at(t).sheet.nodes_m) {
          EXPECT_TRUE(ws.contains(p.x(), p.y())) << name << " " << p.transpose();
        }
      }
    }
  }
}

TEST(Scenarios, HandsRestOnTheSheetWithoutPiercingItOrTheTable) {
  ScenarioOptions with;
  with.with_hands = true;
  for (const std::string& name : scenario_names()) {
    EXPECT_TRUE(make_scenario(name, 2)->at(0).hands.empty()) << name;
    for (std::uint32_t seed = 1; seed <= 4; ++seed) {
      const auto s = make_scenario(name, seed, with);
      for (double t : sample_times(*s)) {
        const WorldState w = s->at(t);
        ASSERT_FALSE(w.hands.empty()) << name;
        for (const HandShape& h : w.hands) {
          ASSERT_EQ(h.parts.size(), 8u);
          EXPECT_GT(sheet_clearance_m(h, w.sheet), 0.5e-3 - 1e-6) << name << " t " << t;
          // Resting: the palm is within a few centimetres of the sheet.
          EXPECT_LT(sheet_clearance_m(h, w.sheet), 0.03) << name << " t " << t;
          for (const Capsule& c : h.parts) {
            EXPECT_GE(std::min(c.a_m.z(), c.b_m.z()) - c.radius_m, -1e-9) << name;
          }
        }
      }
    }
  }
}

TEST(Scenarios, AddedHandsFollowTheSheet) {
  HandOnSheet spec;
  spec.x_mm = 60;
  spec.y_mm = 200;
  spec.arm_angle_rad = M_PI;
  const auto s = with_hands_on_sheet(make_scenario("slide", 9), {spec});
  EXPECT_EQ(s->name(), "slide");
  const WorldState a = s->at(0), b = s->at(s->duration_s());
  ASSERT_EQ(a.hands.size(), 1u);
  // The hand keeps its place relative to its paper point: the palm's capsules stay as far from it
  // (25 mm aside, 15 mm up, radius 15 mm, plus the 0.5 mm clearance lift), the same at both ends.
  const Eigen::Vector3d pa = a.sheet.point_m(60, 200), pb = b.sheet.point_m(60, 200);
  const double rest = std::hypot(25.0, 15.0) * 1e-3 - 15e-3;
  const double da = capsule_distance_m(a.hands[0].parts[0], pa);
  EXPECT_NEAR(da, rest, 0.5e-3);
  EXPECT_NEAR(capsule_distance_m(b.hands[0].parts[0], pb), da, 1e-9);
  EXPECT_NEAR(rest_hand_on_sheet(spec, b.sheet).lift_m, 0.5e-3, 1e-4);
  EXPECT_GT((pa - pb).norm(), 0.1);
}

}  // namespace
}  // namespace papertrack::sim
