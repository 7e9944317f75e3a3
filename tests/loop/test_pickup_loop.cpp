// The pick-up's closed loop in one process (trials::run_pickup_trial): the controller, fed the
// true sheet or the tracked one, picks up the simulated robot's sheet.
#include <gtest/gtest.h>

#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/trials/pickup_trial.hpp"

namespace papertrack::trials {
namespace {

struct Fixture {
  markers::SheetLayout layout = markers::SheetLayout::make({});
  geometry::CameraRig rig = geometry::make_default_rig(15.0);
};

std::string story(const TrialResult& r) {
  std::string s = "seed " + std::to_string(r.seed) + ": " + (r.success ? "success" : r.cause);
  for (const auto& t : r.transitions)
    s += "\n  " + robot::path_string(t.state) + " (" + t.state.reason + ")";
  return s;
}

TEST(PickupLoop, OracleSheetIsPickedUp) {
  const Fixture f;
  TrialOptions options;
  options.seed = 3;
  options.source = SheetSource::kOracle;
  const TrialResult r = run_pickup_trial(options, f.rig, f.layout);
  EXPECT_TRUE(r.success) << story(r);
  // The judge ends the trial at its success, while the controller holds.
  EXPECT_NE(r.outcome, robot::TaskOutcome::kFailed) << story(r);
  EXPECT_NE(r.final_state.find("hold"), std::string::npos) << story(r);
  EXPECT_EQ(r.retries, 0u) << story(r);
  EXPECT_GE(r.verdict.highest_lowest_m, 0.10);
}

TEST(PickupLoop, TrackedPhysicsModelReachesThePinch) {
  const Fixture f;
  TrialOptions options;
  options.seed = 3;
  options.model = models::ModelKind::kPhysics;
  options.stop_at_state = "pinch/close";
  const TrialResult r = run_pickup_trial(options, f.rig, f.layout);
  EXPECT_TRUE(r.reached_stop_state) << story(r);
  EXPECT_GT(r.mean_markers_seen, 20.0);
}

}  // namespace
}  // namespace papertrack::trials
