// Hands placed to hide a share of the markers from the default rig.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <stdexcept>

#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/sim/hiding.hpp"

namespace papertrack::sim {
namespace {

const markers::SheetLayout& layout() {
  static const markers::SheetLayout l = markers::SheetLayout::make(markers::SheetSpec{});
  return l;
}

const std::vector<geometry::PinholeCamera>& rig() {
  static const std::vector<geometry::PinholeCamera> cams = geometry::make_default_rig().cameras();
  return cams;
}

// Markers some camera sees fully.
std::vector<bool> seen(const FrameTruth& t) {
  std::vector<bool> s(t.markers.size(), false);
  for (const CameraTruth& c : t.cameras) {
    for (std::size_t m = 0; m < t.markers.size(); ++m)
      s[m] = s[m] || c.markers[m].fully_visible;
  }
  return s;
}

// The plan's counts, recomputed from scratch: the scenario with the planned hands added.
void expect_plan_holds(const std::string& name, std::uint32_t seed, const HidingPlan& plan) {
  const auto plain = make_scenario(name, seed);
  const auto hidden = with_hands_on_sheet(make_scenario(name, seed), plan.hands);
  for (std::size_t k = 0; k < plan.times_s.size(); ++k) {
    const std::vector<bool> before =
        seen(compute_ground_truth(plain->at(plan.times_s[k]), layout(), rig()));
    const WorldState with = hidden->at(plan.times_s[k]);
    EXPECT_EQ(with.hands.size(), plan.hands.size());
    const std::vector<bool> after = seen(compute_ground_truth(with, layout(), rig()));
    int n_before = 0, n_hidden = 0;
    for (std::size_t m = 0; m < before.size(); ++m) {
      n_before += before[m];
      n_hidden += before[m] && !after[m];
      EXPECT_FALSE(!before[m] && after[m]);  // hands never reveal anything
    }
    EXPECT_EQ(n_before, plan.seen_without[k]) << name;
    EXPECT_EQ(n_hidden, plan.hidden[k]) << name;
    for (std::size_t a = 0; a < with.hands.size(); ++a) {
      for (std::size_t b = a + 1; b < with.hands.size(); ++b) {
        EXPECT_FALSE(hands_overlap(with.hands[a], with.hands[b]));
      }
      EXPECT_GT(sheet_clearance_m(with.hands[a], with.sheet), 0.0);
    }
  }
}

TEST(Hiding, HidesTheRequestedShareOfAFlatSheet) {
  std::cout << "scenario seed  target  hands  hidden/seen   (ms)\n";
  for (std::uint32_t seed : {1u, 2u}) {
    for (double fraction : {0.0, 0.25, 0.5, 0.75}) {
      const auto scenario = make_scenario("flat", seed);
      const auto start = std::chrono::steady_clock::now();
      const HidingPlan plan = plan_hands_to_hide(*scenario, layout(), rig(), fraction, seed);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
      ASSERT_EQ(plan.times_s.size(), 1u);
      std::cout << "flat     " << seed << "     " << std::setw(4) << 100 * fraction << " %  "
                << plan.hands.size() << "      " << plan.hidden[0] << "/" << plan.seen_without[0]
                << "         " << std::setprecision(4) << ms << "\n";
      EXPECT_EQ(plan.markers, 30);
      EXPECT_EQ(plan.seen_without[0], 30);
      EXPECT_EQ(plan.target_hidden[0], static_cast<int>(std::lround(30 * fraction)));
      EXPECT_LE(std::abs(plan.hidden[0] - plan.target_hidden[0]), fraction < 0.7 ? 1 : 3);
      if (fraction == 0) {
        EXPECT_TRUE(plan.hands.empty());
      }
      expect_plan_holds("flat", seed, plan);
    }
  }
}

TEST(Hiding, FollowsATimedScenario) {
  for (const char* name : {"pickup", "bend_grow"}) {
    const auto scenario = make_scenario(name, 4);
    const HidingPlan plan = plan_hands_to_hide(*scenario, layout(), rig(), 0.5, 4);
    ASSERT_EQ(plan.times_s.size(), 5u);
    EXPECT_EQ(plan.times_s.back(), scenario->duration_s());
    std::cout << name << ": hidden";
    for (std::size_t k = 0; k < plan.times_s.size(); ++k) {
      std::cout << " " << plan.hidden[k] << "/" << plan.seen_without[k];
    }
    std::cout << " with " << plan.hands.size() << " hands, mean " << plan.hidden_fraction << "\n";
    EXPECT_NEAR(plan.hidden_fraction, 0.5, 0.15) << name;
    expect_plan_holds(name, 4, plan);
  }
}

TEST(Hiding, OneWorldStateAsWell) {
  const WorldState state = make_scenario("s_bend", 6)->at(0);
  const HidingPlan plan = plan_hands_to_hide(state, layout(), rig(), 0.5, 6);
  ASSERT_EQ(plan.times_s, std::vector<double>{0.0});
  EXPECT_LE(std::abs(plan.hidden[0] - plan.target_hidden[0]), 1);
  expect_plan_holds("s_bend", 6, plan);
}

TEST(Hiding, DeterministicAndChecked) {
  const auto scenario = make_scenario("cylinder", 3);
  const HidingPlan a = plan_hands_to_hide(*scenario, layout(), rig(), 0.25, 9);
  const HidingPlan b = plan_hands_to_hide(*scenario, layout(), rig(), 0.25, 9);
  ASSERT_EQ(a.hands.size(), b.hands.size());
  for (std::size_t k = 0; k < a.hands.size(); ++k) {
    EXPECT_EQ(a.hands[k].x_mm, b.hands[k].x_mm);
    EXPECT_EQ(a.hands[k].arm_angle_rad, b.hands[k].arm_angle_rad);
  }
  EXPECT_THROW(plan_hands_to_hide(*scenario, layout(), rig(), 1.5, 1), std::invalid_argument);
  EXPECT_THROW(plan_hands_to_hide(*scenario, layout(), rig(), -0.1, 1), std::invalid_argument);
  HidingOptions bad;
  bad.candidates = 0;
  EXPECT_THROW(plan_hands_to_hide(*scenario, layout(), rig(), 0.5, 1, bad), std::invalid_argument);
}

}  // namespace
}  // namespace papertrack::sim
