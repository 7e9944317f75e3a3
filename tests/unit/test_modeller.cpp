// tracking::Modeller, the modeller service's core without DDS: cameras as calibrations arrive,
// one tracker rebuild for calibrations that arrive together, frames batched into one model update,
// a camera's newer frame superseding its older, and frames forgotten when the tracker is rebuilt.

#include <gtest/gtest.h>

#include "papertrack/tracking/modeller.hpp"
#include "support/pose_truth.hpp"

namespace papertrack {
namespace {

using testing::default_cameras;
using testing::standard_layout;

tracking::TrackerOptions softmax() {
  tracking::TrackerOptions o;
  o.model = models::ModelKind::kSoftMax;
  return o;
}

// The flat sheet's noise-free detections of one camera.
std::vector<estimation::MarkerPixels> seen_by(std::size_t camera) {
  static const auto all = [] {
    const auto scene = testing::truth_scene("flat", 1);
    return testing::observations_from_truth(scene.truth, {.noise_px = 0.0});
  }();
  return testing::pixels_of(all, camera);
}

// A camera renamed (the rig's cameras are cam0..cam4).
geometry::PinholeCamera renamed(const geometry::PinholeCamera& c, const std::string& id) {
  return geometry::PinholeCamera(id, c.intrinsics(), c.world_T_camera(), c.frame_rate_hz());
}

TEST(Modeller, NothingIsModelledBeforeACalibration) {
  tracking::Modeller modeller(standard_layout(), softmax());
  EXPECT_FALSE(modeller.camera_index("cam0").has_value());
  EXPECT_FALSE(modeller.on_frame({"cam0", 1, 1'000'000}, 0, seen_by(0)));
  EXPECT_EQ(modeller.update(), nullptr);
  EXPECT_EQ(modeller.rebuilds(), 0u);
}

TEST(Modeller, CalibrationsArrivingTogetherCostOneRebuildInNaturalOrder) {
  tracking::Modeller modeller(standard_layout(), softmax());
  const auto& rig = default_cameras();
  EXPECT_TRUE(modeller.on_camera(renamed(rig[0], "cam10")));
  EXPECT_TRUE(modeller.on_camera(renamed(rig[1], "cam2")));
  EXPECT_FALSE(modeller.on_camera(renamed(rig[1], "cam2")));  // the same again: no change
  EXPECT_EQ(modeller.rebuilds(), 0u);                         // not before a frame needs it
  EXPECT_EQ(modeller.camera_ids(), (std::vector<std::string>{"cam2", "cam10"}));
  EXPECT_EQ(modeller.rebuilds(), 1u);
  EXPECT_EQ(modeller.camera_index("cam2"), 0u);
  EXPECT_EQ(modeller.camera_index("cam10"), 1u);
  EXPECT_FALSE(modeller.camera_index("cam3").has_value());
  EXPECT_EQ(modeller.rebuilds(), 1u);
  // A changed calibration (moved camera) rebuilds once more.
  geometry::Pose3 moved = rig[1].world_T_camera();
  moved.translation().x() += 0.01;
  EXPECT_TRUE(modeller.on_camera(
      geometry::PinholeCamera("cam2", rig[1].intrinsics(), moved, rig[1].frame_rate_hz())));
  EXPECT_TRUE(modeller.camera_index("cam2").has_value());
  EXPECT_EQ(modeller.rebuilds(), 2u);
}

TEST(Modeller, FramesThatWaitedTogetherAreOneUpdate) {
  tracking::Modeller modeller(standard_layout(), softmax());
  modeller.use_rig(geometry::CameraRig(default_cameras()));
  EXPECT_FALSE(modeller.on_camera(renamed(default_cameras()[0], "cam9")));  // fixed rig
  for (std::size_t c = 0; c < 5; ++c) {
    const auto index = modeller.camera_index("cam" + std::to_string(c));
    ASSERT_TRUE(index.has_value());
    EXPECT_TRUE(
        modeller.on_frame({"cam" + std::to_string(c), 1, 1'000'000'000}, *index, seen_by(*index)));
  }
  // cam3's next frame arrives before the update: it replaces the first.
  EXPECT_TRUE(modeller.on_frame({"cam3", 2, 1'030'000'000}, 3, seen_by(3)));
  const models::PaperState* state = modeller.update();
  ASSERT_NE(state, nullptr);
  EXPECT_FALSE(state->stale);
  EXPECT_EQ(modeller.updates(), 1u);
  EXPECT_EQ(modeller.deliveries(), 6u);
  EXPECT_EQ(modeller.superseded(), 1u);
  ASSERT_EQ(modeller.frames().size(), 5u);
  for (const auto& f : modeller.frames())
    EXPECT_EQ(f.frame_number, f.camera_id == "cam3" ? 2u : 1u) << f.camera_id;
  EXPECT_NEAR(state->data_time_s, 1.03, 1e-9);
  // Nothing new: no update to publish.
  EXPECT_EQ(modeller.update(), nullptr);
  const auto [update_ms, estimation_ms] = modeller.take_mean_update_ms();
  EXPECT_GT(update_ms, 0.0);
  EXPECT_LE(estimation_ms, update_ms);
}

TEST(Modeller, AnUpdateListsTheNewestFramesWithinItsBound) {
  tracking::Modeller modeller(standard_layout(), softmax(), 2);
  modeller.use_rig(geometry::CameraRig(default_cameras()));
  for (std::size_t c = 0; c < 5; ++c)
    modeller.on_frame({"cam" + std::to_string(c), 7, 1'000'000'000 + static_cast<std::int64_t>(c)},
                      c, seen_by(c));
  ASSERT_NE(modeller.update(), nullptr);
  ASSERT_EQ(modeller.frames().size(), 2u);
  EXPECT_EQ(modeller.frames()[0].camera_id, "cam4");
  EXPECT_EQ(modeller.frames()[1].camera_id, "cam3");
}

TEST(Modeller, ARebuildForgetsTheFramesOfTheOldTracker) {
  tracking::Modeller modeller(standard_layout(), softmax());
  for (std::size_t c = 0; c < 2; ++c)
    modeller.on_camera(default_cameras()[c]);
  ASSERT_EQ(modeller.camera_index("cam0"), 0u);
  EXPECT_TRUE(modeller.on_frame({"cam0", 1, 1'000'000'000}, 0, seen_by(0)));
  modeller.on_camera(default_cameras()[2]);  // a third camera joins mid-batch
  EXPECT_EQ(modeller.camera_index("cam2"), 2u);
  EXPECT_EQ(modeller.update(), nullptr);  // cam0's frame went with the old tracker
  EXPECT_TRUE(modeller.frames().empty());
  EXPECT_FALSE(modeller.on_frame({"cam9", 1, 1'000'000'000}, 3, seen_by(0)));  // no such index
}

}  // namespace
}  // namespace papertrack
