// PaperTracker: asynchronous deliveries from the default rig's cameras, poses, rays, the model.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "papertrack/evaluation/model_error.hpp"
#include "papertrack/tracking/tracker.hpp"
#include "support/pose_truth.hpp"

namespace papertrack {
namespace {

using testing::default_cameras;
using testing::pixels_of;
using testing::standard_layout;

tracking::TrackerOptions options(models::ModelKind kind, double max_age_s = 0.1) {
  tracking::TrackerOptions o;
  o.model = kind;
  o.max_data_age_s = max_age_s;
  return o;
}

struct Scene {
  testing::TruthScene truth;
  std::vector<estimation::MarkerObservation> observations;
};
Scene scene(const char* name) {
  Scene s{testing::truth_scene(name, 1), {}};
  s.observations = testing::observations_from_truth(s.truth.truth, {.noise_px = 0.2});
  return s;
}

TEST(PaperTracker, EveryModelTracksAFlatSheetFromAllCameras) {
  const Scene flat = scene("flat");
  for (const auto kind :
       {models::ModelKind::kSoftMax, models::ModelKind::kPhysics, models::ModelKind::kIsometric}) {
    tracking::PaperTracker tracker(default_cameras(), standard_layout(), options(kind));
    EXPECT_EQ(tracker.model_kind(), kind);
    const models::PaperState* s = nullptr;
    for (int round = 0; round < 4; ++round) {
      for (std::size_t c = 0; c < default_cameras().size(); ++c) {
        s = &tracker.deliver(c, 0.01 * static_cast<double>(5 * round + static_cast<int>(c)),
                             pixels_of(flat.observations, c));
      }
    }
    ASSERT_NE(s, nullptr);
    EXPECT_FALSE(s->stale) << models::to_string(kind);
    EXPECT_EQ(tracker.last_stats().fresh_cameras, 5);
    EXPECT_EQ(tracker.last_poses().size(), 30u);
    std::size_t dots = 0;
    for (const auto& o : flat.observations)
      dots += o.dots.size();
    EXPECT_EQ(tracker.last_rays().size(), dots);
    const auto e = evaluation::model_error(*s, flat.truth.state.sheet, standard_layout());
    EXPECT_LT(e.surface_rms_mm, 1.0) << models::to_string(kind);
    EXPECT_NEAR(s->data_time_s, 0.01 * 19, 1e-12);
    EXPECT_GT(tracker.last_timing().total_s, 0.0);
    EXPECT_GE(tracker.last_timing().total_s, tracker.last_timing().model_s);
  }
}

TEST(PaperTracker, RaysPointAtTheDots) {
  const Scene bent = scene("s_bend");
  tracking::PaperTracker tracker(default_cameras(), standard_layout(),
                                 options(models::ModelKind::kSoftMax));
  tracker.deliver(2, 0.0, pixels_of(bent.observations, 2));
  ASSERT_FALSE(tracker.last_rays().empty());
  for (const models::DotRay& ray : tracker.last_rays()) {
    EXPECT_EQ(ray.camera_index, 2u);
    const auto truth = testing::true_dots(bent.truth.truth, ray.marker_id);
    const Eigen::Vector3d x = truth.at(estimation::dot_key(ray.bar, ray.index));
    const Eigen::Vector3d d = x - ray.origin_m;
    // Distance of the true dot from the ray, against the pixel noise (0.2 px at ~1 m, f ~1000 px).
    EXPECT_LT((d - d.dot(ray.direction) * ray.direction).norm(), 1.5e-3);
    EXPECT_NEAR(ray.direction.norm(), 1.0, 1e-12);
  }
}

TEST(PaperTracker, OldDataAgesOut) {
  const Scene flat = scene("flat");
  tracking::PaperTracker tracker(default_cameras(), standard_layout(),
                                 options(models::ModelKind::kSoftMax, 0.1));
  tracker.deliver(0, 0.0, pixels_of(flat.observations, 0));
  tracker.deliver(1, 0.05, pixels_of(flat.observations, 1));
  EXPECT_EQ(tracker.last_stats().fresh_cameras, 2);
  tracker.deliver(2, 1.0, pixels_of(flat.observations, 2));
  EXPECT_EQ(tracker.last_stats().fresh_cameras, 1);
  for (const auto& pose : tracker.last_poses())
    EXPECT_EQ(pose.cameras_used, std::vector<std::size_t>{2});
  // A camera that now sees nothing, alone and fresh: no data, stale.
  const auto& s = tracker.deliver(2, 1.1, {});
  EXPECT_TRUE(s.stale);
  EXPECT_TRUE(s.initialised);
}

TEST(PaperTracker, DeliveriesStoredTogetherAreTakenInByOneUpdate) {
  const Scene flat = scene("flat");
  for (const auto kind :
       {models::ModelKind::kSoftMax, models::ModelKind::kPhysics, models::ModelKind::kIsometric}) {
    tracking::PaperTracker tracker(default_cameras(), standard_layout(), options(kind));
    for (std::size_t c = 0; c < default_cameras().size(); ++c)
      EXPECT_TRUE(
          tracker.store(c, 0.002 * static_cast<double>(c), pixels_of(flat.observations, c)));
    // Older than camera 0's latest: counted, not accepted.
    EXPECT_FALSE(tracker.store(0, -1.0, pixels_of(flat.observations, 0)));
    EXPECT_FALSE(tracker.state().initialised);  // store() alone does not touch the model

    const models::PaperState& s = tracker.update();
    EXPECT_EQ(s.updates, 1u) << models::to_string(kind);
    EXPECT_FALSE(s.stale);
    EXPECT_NEAR(s.data_time_s, 0.008, 1e-12);
    const tracking::UpdateStats& stats = tracker.last_stats();
    EXPECT_EQ(stats.deliveries, 6);
    EXPECT_EQ(stats.accepted, 5);
    EXPECT_EQ(stats.fresh_cameras, 5);
    EXPECT_EQ(tracker.last_poses().size(), 30u);
    EXPECT_LT(evaluation::model_error(s, flat.truth.state.sheet, standard_layout()).surface_rms_mm,
              1.0)
        << models::to_string(kind);

    // The next update starts afresh: nothing stored since, no data.
    EXPECT_TRUE(tracker.update().stale);
    EXPECT_EQ(tracker.last_stats().deliveries, 0);
  }
}

TEST(PaperTracker, BadInputNeverCrashesAndSaysStale) {
  const Scene flat = scene("flat");
  tracking::PaperTracker tracker(default_cameras(), standard_layout(),
                                 options(models::ModelKind::kPhysics));
  EXPECT_TRUE(tracker.deliver(0, 0.0, {}).stale);
  ASSERT_FALSE(tracker.deliver(0, 0.0, pixels_of(flat.observations, 0)).stale);
  const std::vector<Eigen::Vector3d> good = tracker.state().surface.nodes_m;

  // Camera out of range, non-finite time, out of order: nothing stored, stale.
  EXPECT_TRUE(tracker.deliver(99, 0.1, pixels_of(flat.observations, 0)).stale);
  EXPECT_EQ(tracker.last_stats().accepted, 0);
  EXPECT_TRUE(
      tracker.deliver(1, std::numeric_limits<double>::quiet_NaN(), pixels_of(flat.observations))
          .stale);
  EXPECT_TRUE(tracker.deliver(0, -1.0, pixels_of(flat.observations, 0)).stale);
  EXPECT_EQ(tracker.state().surface.nodes_m, good);

  // NaN pixels and unknown ids are dropped; with nothing left the model has no data.
  std::vector<estimation::MarkerPixels> nan = pixels_of(flat.observations, 0);
  std::size_t dots = 0;
  for (auto& m : nan)
    for (auto& d : m.dots) {
      d.pixel_px.x() = std::numeric_limits<double>::quiet_NaN();
      ++dots;
    }
  EXPECT_TRUE(tracker.deliver(0, 0.2, nan).stale);
  EXPECT_EQ(tracker.last_stats().dots_dropped, static_cast<int>(dots));
  EXPECT_EQ(tracker.last_stats().markers_dropped, static_cast<int>(nan.size()));

  std::vector<estimation::MarkerPixels> unknown = pixels_of(flat.observations, 0);
  for (auto& m : unknown)
    m.marker_id += 100000;
  EXPECT_TRUE(tracker.deliver(0, 0.3, unknown).stale);
  EXPECT_EQ(tracker.last_stats().markers_dropped, static_cast<int>(unknown.size()));

  // Dots the marker does not have: dropped (the paper positions of the others come from the
  // layout). Every camera, as one camera alone gives single-view poses whose depth is only good
  // to a few millimetres.
  for (std::size_t c = 0; c < default_cameras().size(); ++c) {
    std::vector<estimation::MarkerPixels> odd = pixels_of(flat.observations, c);
    for (auto& m : odd)
      m.dots.push_back({7, 9, {10, 10}});
    EXPECT_FALSE(tracker.deliver(c, 0.4 + 0.001 * static_cast<double>(c), odd).stale);
    EXPECT_EQ(tracker.last_stats().dots_dropped, static_cast<int>(odd.size()));
  }
  for (int i = 0; i < 10; ++i)
    tracker.deliver(0, 0.41 + 0.001 * i, pixels_of(flat.observations, 0));
  EXPECT_EQ(tracker.last_poses().size(), 30u);
  EXPECT_LT(evaluation::model_error(tracker.state(), flat.truth.state.sheet, standard_layout())
                .surface_rms_mm,
            1.0);

  tracker.reset();
  EXPECT_FALSE(tracker.state().initialised);
  EXPECT_THROW(tracking::PaperTracker({}, standard_layout()), std::invalid_argument);
}

}  // namespace
}  // namespace papertrack
