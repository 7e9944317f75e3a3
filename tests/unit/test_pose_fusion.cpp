// LatestObservations: the latest detections of each camera within an age of the newest, and the
// estimate made from them while cameras deliver at their own times.
#include <gtest/gtest.h>

#include <cmath>

#include "papertrack/estimation/latest_observations.hpp"
#include "papertrack/estimation/pose_estimator.hpp"
#include "support/pose_truth.hpp"

namespace papertrack::estimation {
namespace {

MarkerObservation marker(int id, double x_px) {
  MarkerObservation m;
  m.marker_id = id;
  m.camera_index = 42;  // overwritten by update()
  m.dots.push_back({0, 0, {1.0, 2.0}, {x_px, 5.0}});
  return m;
}

TEST(LatestObservations, KeepsTheLatestOfEachCameraWithinTheAge) {
  LatestObservations latest(3, 0.1);
  EXPECT_FALSE(latest.newest_time_s());
  EXPECT_TRUE(latest.fresh().empty());
  const std::vector<MarkerObservation> a = {marker(216, 1.0), marker(217, 2.0)};
  const std::vector<MarkerObservation> b = {marker(216, 3.0)};
  EXPECT_TRUE(latest.update(0, 1.00, a));
  EXPECT_TRUE(latest.update(1, 1.05, b));
  EXPECT_EQ(*latest.newest_time_s(), 1.05);
  EXPECT_EQ(*latest.capture_time_s(0), 1.00);
  EXPECT_FALSE(latest.capture_time_s(2));
  std::span<const MarkerObservation> fresh = latest.fresh();
  ASSERT_EQ(fresh.size(), 3u);
  EXPECT_EQ(fresh[0].camera_index, 0u);
  EXPECT_EQ(fresh[1].camera_index, 0u);
  EXPECT_EQ(fresh[2].camera_index, 1u);
  EXPECT_EQ(fresh[2].dots[0].pixel_px.x(), 3.0);

  // Camera 2 delivers at 1.14 s: camera 0 (0.14 s old) drops out, camera 1 (0.09 s) stays.
  EXPECT_TRUE(latest.update(2, 1.14, b));
  EXPECT_FALSE(latest.is_fresh(0));
  EXPECT_TRUE(latest.is_fresh(1));
  EXPECT_TRUE(latest.is_fresh(2));
  fresh = latest.fresh();
  ASSERT_EQ(fresh.size(), 2u);
  EXPECT_EQ(fresh[0].camera_index, 1u);
  EXPECT_EQ(fresh[1].camera_index, 2u);

  // A camera that saw nothing replaces its old markers with none.
  EXPECT_TRUE(latest.update(1, 1.21, {}));
  fresh = latest.fresh();
  ASSERT_EQ(fresh.size(), 1u);
  EXPECT_EQ(fresh[0].camera_index, 2u);

  latest.clear();
  EXPECT_FALSE(latest.newest_time_s());
  EXPECT_TRUE(latest.fresh().empty());
}

TEST(LatestObservations, RefusesOutOfOrderAndBadDeliveries) {
  LatestObservations latest(2, 0.1);
  const std::vector<MarkerObservation> a = {marker(216, 1.0)};
  const std::vector<MarkerObservation> b = {marker(216, 9.0)};
  EXPECT_TRUE(latest.update(0, 2.0, a));
  EXPECT_FALSE(latest.update(0, 1.9, b));  // older than what camera 0 delivered
  EXPECT_FALSE(latest.update(2, 2.0, b));  // no camera 2
  EXPECT_FALSE(latest.update(1, std::nan(""), b));
  EXPECT_FALSE(latest.update(1, INFINITY, b));
  ASSERT_EQ(latest.fresh().size(), 1u);
  EXPECT_EQ(latest.fresh()[0].dots[0].pixel_px.x(), 1.0);
  EXPECT_TRUE(latest.update(0, 2.0, b));  // the same time again replaces
  EXPECT_EQ(latest.fresh()[0].dots[0].pixel_px.x(), 9.0);
  EXPECT_FALSE(latest.is_fresh(5));
  EXPECT_THROW(LatestObservations(0), std::invalid_argument);
  EXPECT_THROW(LatestObservations(2, -0.1), std::invalid_argument);
  EXPECT_THROW(LatestObservations(2, std::nan("")), std::invalid_argument);
}

TEST(LatestObservations, EstimatesFromCamerasDeliveringAtTheirOwnTimes) {
  // A sheet sliding across the table, five cameras at 15 Hz with staggered shutters: each
  // delivery updates the estimate from the fresh views. With a 10 ms age only the newest camera
  // counts (single views); with 0.1 s all cameras count, and the motion between their captures
  // shows up as disagreeing views.
  const std::unique_ptr<sim::Scenario> slide = sim::make_scenario("slide", 3);
  const auto& cameras = testing::default_cameras();
  PoseEstimator estimator(cameras);
  for (double max_age_s : {0.01, 0.1}) {
    LatestObservations latest(cameras.size(), max_age_s);
    int multi = 0, single = 0;
    for (int frame = 0; frame < 6; ++frame) {
      for (std::size_t c = 0; c < cameras.size(); ++c) {
        const double t_s = 1.0 + frame / 15.0 + static_cast<double>(c) * 0.012;
        const sim::WorldState state = slide->at(t_s);
        const sim::FrameTruth truth =
            sim::compute_ground_truth(state, testing::standard_layout(), cameras);
        std::vector<MarkerObservation> seen;
        for (MarkerObservation& m : testing::observations_from_truth(truth)) {
          if (m.camera_index == c) seen.push_back(std::move(m));
        }
        ASSERT_TRUE(latest.update(c, t_s, seen));
        for (const MarkerObservation& m : latest.fresh()) {
          EXPECT_LE(*latest.newest_time_s() - *latest.capture_time_s(m.camera_index), max_age_s);
        }
        for (const MarkerPose& p : estimator.estimate(latest.fresh())) {
          (p.source == PoseSource::kMultiView ? multi : single)++;
          if (max_age_s < 0.012) {
            EXPECT_EQ(p.cameras_used, std::vector<std::size_t>{c});
          }
        }
      }
    }
    if (max_age_s < 0.012) {
      EXPECT_EQ(multi, 0);
      EXPECT_GT(single, 100);
    } else {
      EXPECT_GT(multi, single);
    }
  }
}

}  // namespace
}  // namespace papertrack::estimation
