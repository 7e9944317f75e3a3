// The Bullet soft-body model against the synthetic world's ground truth.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "papertrack/evaluation/model_error.hpp"
#include "papertrack/models/physics_model.hpp"
#include "support/dot_rays.hpp"

namespace papertrack {
namespace {

using testing::checkerboard_ids;
using testing::model_frame;
using testing::standard_layout;
using testing::truth_scene;

evaluation::ModelError error_of(const models::PaperState& s, const testing::ModelFrame& f) {
  return evaluation::model_error(s, f.scene.state.sheet, standard_layout());
}

TEST(PhysicsModel, FirstUpdateStartsAtTheObservation) {
  // No fall from a flat start: one update already puts a bent sheet near the truth.
  const auto frame = model_frame(truth_scene("cylinder", 1), 0.2, 1);
  models::PhysicsModel model(standard_layout());
  const models::PaperState& s = model.update(frame.input());
  EXPECT_TRUE(s.initialised);
  EXPECT_FALSE(s.stale);
  EXPECT_EQ(s.kind, models::ModelKind::kPhysics);
  EXPECT_LT(error_of(s, frame).surface_rms_mm, 3.0);
}

TEST(PhysicsModel, FlatSheetWithinAMillimetre) {
  for (const auto control :
       {models::ControlPoints::kMarkerCentres, models::ControlPoints::kMarkerPatches}) {
    const auto frame = model_frame(truth_scene("flat", 1), 0.2, 1);
    models::PhysicsOptions options;
    options.control = control;
    models::PhysicsModel model(standard_layout(), options);
    for (int i = 0; i < 20; ++i)
      model.update(frame.input());
    const auto e = error_of(model.state(), frame);
    EXPECT_LT(e.surface_rms_mm, 0.5) << static_cast<int>(control);
    EXPECT_LT(e.surface_max_mm, 1.5) << static_cast<int>(control);
    EXPECT_LT(e.edge_max_percent, 1.0) << static_cast<int>(control);
    EXPECT_EQ(model.state().face_up, markers::Face::kFront);
    // Resting on the table: no node below it by more than the contact tolerance.
    for (const auto& x : model.state().surface.nodes_m)
      EXPECT_GT(x.z(), -0.3e-3);
  }
}

TEST(PhysicsModel, BentSheetsWithinBounds) {
  // Measured (docs/models.md): cylinder 0.5 mm, s_bend 0.3 mm RMS with every marker seen.
  for (const char* scenario : {"cylinder", "s_bend"}) {
    const auto frame = model_frame(truth_scene(scenario, 1), 0.2, 1);
    models::PhysicsModel model(standard_layout());
    for (int i = 0; i < 30; ++i)
      model.update(frame.input());
    const auto e = error_of(model.state(), frame);
    EXPECT_LT(e.surface_rms_mm, 1.5) << scenario;
    EXPECT_LT(e.surface_max_mm, 6.0) << scenario;
    EXPECT_LT(e.seen_center_rms_mm, 0.5) << scenario;
    EXPECT_LT(e.edge_rms_percent, 1.0) << scenario;
  }
}

TEST(PhysicsModel, StableOverManyNoisyUpdatesWithAndWithoutGravity) {
  for (const double gravity : {0.0, 9.81}) {
    models::PhysicsOptions options;
    options.gravity_m_s2 = gravity;
    models::PhysicsModel model(standard_layout(), options);
    const auto scene = truth_scene("s_bend", 3);
    double worst_rms = 0, worst_edge = 0;
    for (int i = 0; i < 100; ++i) {
      const auto frame = model_frame(scene, 0.5, static_cast<std::uint32_t>(i + 1));
      const models::PaperState& s = model.update(frame.input());
      ASSERT_FALSE(s.stale) << i;
      for (const auto& x : s.surface.nodes_m)
        ASSERT_TRUE(x.allFinite()) << i;
      const auto e = error_of(s, frame);
      if (i >= 10) worst_rms = std::max(worst_rms, e.surface_rms_mm);
      // Gravity stretches the sheet a little more (the link solver's few sweeps per substep).
      ASSERT_LT(e.edge_rms_percent, gravity > 0 ? 1.5 : 0.8)
          << "update " << i << " gravity " << gravity;
      if (i >= 10) worst_edge = std::max(worst_edge, e.edge_rms_percent);
    }
    EXPECT_LT(worst_rms, gravity > 0 ? 3.0 : 1.5) << gravity;
    std::printf("gravity %.2f: worst surface RMS %.2f mm, worst edge RMS %.2f %%\n", gravity,
                worst_rms, worst_edge);
    EXPECT_EQ(model.state().updates, 100u);
  }
}

TEST(PhysicsModel, HiddenMarkersAreLeftToThePhysics) {
  // Tracked whole, then half the markers covered: the covered part keeps its shape (memory), so
  // the error stays far below what the soft-max blend makes of the same input.
  const auto& layout = standard_layout();
  const auto whole = model_frame(truth_scene("cylinder", 1), 0.2, 1);
  const std::vector<int> hidden = checkerboard_ids(0);
  const auto half = model_frame(truth_scene("cylinder", 1), 0.2, 2, hidden);
  models::PhysicsModel model(layout);
  for (int i = 0; i < 20; ++i)
    model.update(whole.input());
  for (int i = 0; i < 50; ++i)
    model.update(half.input());
  const models::PaperState& s = model.update(half.input());
  const auto e = error_of(s, half);
  EXPECT_EQ(e.hidden_markers, static_cast<int>(hidden.size()));
  EXPECT_LT(e.surface_rms_mm, 1.5);
  EXPECT_LT(e.hidden_center_rms_mm, 2.0);
  EXPECT_LT(e.edge_rms_percent, 1.0);
  for (const auto& m : s.markers) {
    const bool is_hidden = std::find(hidden.begin(), hidden.end(), m.id) != hidden.end();
    EXPECT_EQ(m.seen, !is_hidden);
  }
}

TEST(PhysicsModel, TheTableStopsTheSheet) {
  // Observations that pull every marker 10 mm into the table: the sheet stays on it.
  const auto frame = model_frame(truth_scene("flat", 1), 0.0, 1);
  std::vector<estimation::MarkerPose> below = frame.poses;
  for (auto& p : below) {
    p.world_T_marker.translation().z() -= 0.01;
    for (auto& d : p.dots)
      d.world_m.z() -= 0.01;
  }
  models::PhysicsModel model(standard_layout());
  model.update(frame.input());
  for (int i = 0; i < 30; ++i)
    model.update({0.0, below, {}});
  for (const auto& x : model.state().surface.nodes_m)
    EXPECT_GT(x.z(), -1.5e-3);
}

TEST(PhysicsModel, BadInputKeepsTheStateAndSaysStale) {
  const auto frame = model_frame(truth_scene("s_bend", 1), 0.2, 1);
  models::PhysicsModel model(standard_layout());
  EXPECT_TRUE(model.update({}).stale);
  EXPECT_FALSE(model.state().initialised);
  model.update(frame.input());
  const std::vector<Eigen::Vector3d> good = model.update(frame.input()).surface.nodes_m;

  std::vector<estimation::MarkerPose> nan_poses = frame.poses;
  for (auto& p : nan_poses)
    p.world_T_marker.linear()(0, 0) = std::numeric_limits<double>::quiet_NaN();
  std::vector<estimation::MarkerPose> unknown = frame.poses;
  for (auto& p : unknown)
    p.marker_id = -p.marker_id - 1;
  for (const models::ModelInput& input :
       {models::ModelInput{}, models::ModelInput{1.0, nan_poses, {}},
        models::ModelInput{1.0, unknown, {}}}) {
    const models::PaperState& s = model.update(input);
    EXPECT_TRUE(s.stale);
    EXPECT_EQ(s.surface.nodes_m, good);
    EXPECT_EQ(s.updates, 2u);
  }
  EXPECT_FALSE(model.update(frame.input()).stale);
}

TEST(PhysicsModel, ResetAndRebuildAreClean) {
  // Under the sanitizer build, LeakSanitizer checks that every Bullet object is released.
  const auto frame = model_frame(truth_scene("flat", 1), 0.2, 1);
  models::PhysicsModel model(standard_layout());
  for (int round = 0; round < 3; ++round) {
    model.update(frame.input());
    EXPECT_TRUE(model.state().initialised);
    model.reset();
    EXPECT_FALSE(model.state().initialised);
    EXPECT_EQ(model.state().updates, 0u);
  }
  EXPECT_THROW(models::PhysicsModel(standard_layout(), {.substeps = 0}), std::invalid_argument);
  EXPECT_THROW(models::PhysicsModel(standard_layout(), {.margin_m = 0}), std::invalid_argument);
}

}  // namespace
}  // namespace papertrack
