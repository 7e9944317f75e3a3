// PoseEstimator: multi-view fusion, single-view fallback, outlier views and bad input, against
// the synthetic world's ground truth on the default rig.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <random>

#include "papertrack/estimation/pose_estimator.hpp"
#include "support/pose_truth.hpp"

namespace papertrack::estimation {
namespace {

using testing::default_cameras;
using testing::rotation_error_deg;
using testing::standard_layout;

// Cameras that fully see each marker, by id.
std::map<int, std::vector<std::size_t>> seeing_cameras(const sim::FrameTruth& truth) {
  std::map<int, std::vector<std::size_t>> out;
  for (std::size_t c = 0; c < truth.cameras.size(); ++c) {
    for (const sim::MarkerView& v : truth.cameras[c].markers) {
      if (v.fully_visible) out[v.marker_id].push_back(c);
    }
  }
  return out;
}

struct Errors {
  int poses = 0, dots = 0;
  double center_sq_mm = 0, angle_sq_deg = 0, dot_sq_mm = 0, center_max_mm = 0, angle_max_deg = 0;
  double center_rms_mm() const { return std::sqrt(center_sq_mm / poses); }
  double angle_rms_deg() const { return std::sqrt(angle_sq_deg / poses); }
  double dot_rms_mm() const { return std::sqrt(dot_sq_mm / dots); }

  void add(const MarkerPose& pose, const testing::TruthScene& scene) {
    const geometry::Pose3 truth =
        testing::true_world_T_marker(scene.state, *standard_layout().find(pose.marker_id));
    const double c = (pose.center_m() - truth.translation()).norm() * 1e3;
    const double a = rotation_error_deg(pose.world_T_marker.linear(), truth.linear());
    ++poses;
    center_sq_mm += c * c;
    angle_sq_deg += a * a;
    center_max_mm = std::max(center_max_mm, c);
    angle_max_deg = std::max(angle_max_deg, a);
    const std::map<int, Eigen::Vector3d> true_dots =
        testing::true_dots(scene.truth, pose.marker_id);
    for (const EstimatedDot& d : pose.dots) {
      if (d.views < 2) continue;
      dot_sq_mm += (d.world_m - true_dots.at(dot_key(d.bar, d.index))).squaredNorm() * 1e6;
      ++dots;
    }
  }
};

TEST(PoseEstimator, ExactPixelsGiveExactPosesFromEveryCameraThatSeesTheMarker) {
  PoseEstimator estimator(default_cameras());
  for (const char* scenario : {"flat", "flipped"}) {
    for (std::uint32_t seed : {1u, 2u}) {
      const testing::TruthScene scene = testing::truth_scene(scenario, seed);
      const std::vector<MarkerObservation> obs = testing::observations_from_truth(scene.truth);
      const std::span<const MarkerPose> poses = estimator.estimate(obs);
      const auto seeing = seeing_cameras(scene.truth);
      ASSERT_EQ(poses.size(), seeing.size());
      Errors e;
      int previous_id = -1;
      for (const MarkerPose& p : poses) {
        EXPECT_GT(p.marker_id, previous_id);  // ascending ids
        previous_id = p.marker_id;
        EXPECT_EQ(p.cameras_used, seeing.at(p.marker_id));
        EXPECT_EQ(p.views_used, static_cast<int>(p.cameras_used.size()));
        EXPECT_EQ(p.views_dropped, 0);
        EXPECT_EQ(p.source, p.views_used >= 2 ? PoseSource::kMultiView : PoseSource::kSingleView);
        EXPECT_LT(p.residual_rms_px, 1e-6);
        EXPECT_EQ(p.dots.size(), standard_layout().find(p.marker_id)->dots.size());
        e.add(p, scene);
      }
      EXPECT_LT(e.center_max_mm, 1e-6) << scenario;
      EXPECT_LT(e.angle_max_deg, 1e-6) << scenario;
      EXPECT_LT(e.dot_rms_mm(), 1e-6) << scenario;
      const EstimateStats& s = estimator.last_stats();
      EXPECT_EQ(s.observations, static_cast<int>(obs.size()));
      EXPECT_EQ(s.markers, static_cast<int>(seeing.size()));
      EXPECT_EQ(s.multi_view + s.single_view, static_cast<int>(poses.size()));
      EXPECT_EQ(s.refused + s.views_dropped + s.bad_observations + s.duplicate_views, 0);
    }
  }
}

Errors noisy_errors(const EstimatorOptions& options, const char* scenario, double noise_px,
                    int seeds) {
  PoseEstimator estimator(default_cameras(), options);
  Errors e;
  for (int seed = 1; seed <= seeds; ++seed) {
    const testing::TruthScene scene = testing::truth_scene(scenario, std::uint32_t(seed));
    testing::ObservationOptions o;
    o.noise_px = noise_px;
    o.seed = std::uint32_t(100 + seed);
    for (const MarkerPose& p :
         estimator.estimate(testing::observations_from_truth(scene.truth, o))) {
      EXPECT_EQ(p.source, PoseSource::kMultiView);
      e.add(p, scene);
    }
  }
  return e;
}

TEST(PoseEstimator, NoisyPixelsOnFlatSheets) {
  // The target for all markers visible: marker centres <= 0.5 mm RMS.
  EstimatorOptions paper;  // absolute orientation only, no joint refinement
  paper.multi_view_refine.method = RefineMethod::kNone;
  EstimatorOptions ceres;
  ceres.multi_view_refine.method = RefineMethod::kCeres;
  for (double noise_px : {0.1, 0.3}) {
    const Errors fused = noisy_errors(EstimatorOptions{}, "flat", noise_px, 6);
    const Errors plain = noisy_errors(paper, "flat", noise_px, 6);
    const Errors with_ceres = noisy_errors(ceres, "flat", noise_px, 6);
    std::cout << "multi view, " << noise_px << " px, " << fused.poses
              << " poses: centre RMS / max mm, angle RMS / max deg, dots RMS mm\n  absolute "
              << "orientation " << plain.center_rms_mm() << " / " << plain.center_max_mm << ", "
              << plain.angle_rms_deg() << " / " << plain.angle_max_deg << ", " << plain.dot_rms_mm()
              << "\n  + joint refinement " << fused.center_rms_mm() << " / " << fused.center_max_mm
              << ", " << fused.angle_rms_deg() << " / " << fused.angle_max_deg << ", "
              << fused.dot_rms_mm() << "\n";
    EXPECT_EQ(fused.poses, 6 * 30);
    EXPECT_LT(fused.center_rms_mm(), noise_px);  // 0.1 px: ~0.05 mm; 0.3 px: ~0.15 mm
    EXPECT_LT(fused.dot_rms_mm(), 1.8 * noise_px);
    EXPECT_LT(fused.angle_rms_deg(), 0.85 * plain.angle_rms_deg());
    EXPECT_NEAR(with_ceres.center_rms_mm(), fused.center_rms_mm(), 1e-3);
    EXPECT_NEAR(with_ceres.angle_rms_deg(), fused.angle_rms_deg(), 1e-3);
  }
}

TEST(PoseEstimator, DropsTheViewThatDisagrees) {
  const testing::TruthScene scene = testing::truth_scene("flat", 3);
  testing::ObservationOptions o;
  o.noise_px = 0.2;
  std::vector<MarkerObservation> obs = testing::observations_from_truth(scene.truth, o);
  const auto seeing = seeing_cameras(scene.truth);
  // Shift one view of every marker that three or more cameras see by 20 px.
  std::map<int, std::size_t> shifted;
  for (MarkerObservation& m : obs) {
    if (seeing.at(m.marker_id).size() < 3 || shifted.count(m.marker_id)) continue;
    if (m.camera_index != seeing.at(m.marker_id)[1]) continue;
    for (DotObservation& d : m.dots)
      d.pixel_px += Eigen::Vector2d(20.0, 0.0);
    shifted[m.marker_id] = m.camera_index;
  }
  ASSERT_GT(shifted.size(), 10u);

  PoseEstimator estimator(default_cameras());
  EstimatorOptions keep_all;
  keep_all.max_view_rms_px = 1e9;
  PoseEstimator trusting(default_cameras(), keep_all);
  const std::span<const MarkerPose> poses = estimator.estimate(obs);
  const std::span<const MarkerPose> kept = trusting.estimate(obs);
  ASSERT_EQ(poses.size(), kept.size());
  Errors with_rejection, without;
  int dropped = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const MarkerPose& p = poses[i];
    const auto it = shifted.find(p.marker_id);
    if (it == shifted.end()) {
      EXPECT_EQ(p.views_dropped, 0);
      continue;
    }
    EXPECT_EQ(p.views_dropped, 1) << p.marker_id;
    EXPECT_EQ(std::count(p.cameras_used.begin(), p.cameras_used.end(), it->second), 0);
    EXPECT_EQ(p.views_used, static_cast<int>(seeing.at(p.marker_id).size()) - 1);
    EXPECT_EQ(p.source, PoseSource::kMultiView);
    EXPECT_LT(p.residual_rms_px, 1.0);
    dropped += p.views_dropped;
    with_rejection.add(p, scene);
    without.add(kept[i], scene);
  }
  EXPECT_EQ(estimator.last_stats().views_dropped, dropped);
  std::cout << shifted.size() << " markers with one view 20 px off: centre RMS "
            << with_rejection.center_rms_mm() << " mm with the view dropped, "
            << without.center_rms_mm() << " mm with it kept\n";
  EXPECT_LT(with_rejection.center_rms_mm(), 0.3);
  EXPECT_GT(without.center_rms_mm(), 3 * with_rejection.center_rms_mm());
}

TEST(PoseEstimator, TwoDisagreeingViewsFallBackToOne) {
  // With two views, an error along the epipolar line only moves the marker along the other
  // view's ray and cannot be seen; a shift across it can.
  const testing::TruthScene scene = testing::truth_scene("flat", 4);
  std::vector<MarkerObservation> obs = testing::observations_from_truth(scene.truth);
  const int id = obs.front().marker_id;
  std::vector<MarkerObservation> two;
  for (const MarkerObservation& m : obs) {
    if (m.marker_id == id && two.size() < 2) two.push_back(m);
  }
  ASSERT_EQ(two.size(), 2u);
  const geometry::PinholeCamera& a = default_cameras()[two[0].camera_index];
  const geometry::PinholeCamera& b = default_cameras()[two[1].camera_index];
  const geometry::Ray3 ray = a.back_project(two[0].dots[0].pixel_px);
  const Eigen::Vector2d along = (*b.project(ray.at(0.9)) - *b.project(ray.at(0.7))).normalized();
  const Eigen::Vector2d across(-along.y(), along.x());
  for (DotObservation& d : two[1].dots)
    d.pixel_px += 20.0 * across;
  PoseEstimator estimator(default_cameras());
  const std::span<const MarkerPose> poses = estimator.estimate(two);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ(poses[0].source, PoseSource::kSingleView);
  EXPECT_EQ(poses[0].views_used, 1);
  EXPECT_EQ(poses[0].views_dropped, 1);
  // The one kept explains its own dots (either view does: a shift is nearly a rigid motion).
  EXPECT_LT(poses[0].residual_rms_px, 0.05);
}

TEST(PoseEstimator, SingleViewFallback) {
  const testing::TruthScene scene = testing::truth_scene("flat", 5);
  std::vector<MarkerObservation> obs = testing::observations_from_truth(scene.truth);
  std::erase_if(obs, [](const MarkerObservation& m) { return m.camera_index != 0; });
  ASSERT_FALSE(obs.empty());
  PoseEstimator estimator(default_cameras());
  const std::span<const MarkerPose> poses = estimator.estimate(obs);
  ASSERT_EQ(poses.size(), obs.size());
  Errors e;
  for (const MarkerPose& p : poses) {
    EXPECT_EQ(p.source, PoseSource::kSingleView);
    EXPECT_EQ(p.cameras_used, std::vector<std::size_t>{0});
    for (const EstimatedDot& d : p.dots) {
      EXPECT_EQ(d.views, 1);
      // A dot seen once is the plane's point at its paper position.
      const Eigen::Vector3d model =
          marker_point_m(d.paper_mm, {standard_layout().find(p.marker_id)->center_mm.x,
                                      standard_layout().find(p.marker_id)->center_mm.y});
      EXPECT_LT((d.world_m - p.world_T_marker * model).norm(), 1e-12);
    }
    e.add(p, scene);
  }
  EXPECT_LT(e.center_max_mm, 1e-6);  // exact pixels
  EXPECT_EQ(estimator.last_stats().single_view, static_cast<int>(poses.size()));
}

TEST(PoseEstimator, ViewsSharingNoDotStartFromOneView) {
  // Each of two views keeps alternate dots, so no dot is seen twice: nothing to triangulate,
  // and the pose comes from one view's closed form refined over both.
  const testing::TruthScene scene = testing::truth_scene("flat", 6);
  testing::ObservationOptions o;
  o.noise_px = 0.2;
  const std::vector<MarkerObservation> obs = testing::observations_from_truth(scene.truth, o);
  std::map<int, std::vector<MarkerObservation>> by_id;
  for (const MarkerObservation& m : obs)
    by_id[m.marker_id].push_back(m);
  std::vector<MarkerObservation> split;
  for (auto& [id, views] : by_id) {
    // Halves of 13 or more dots: enough for a homography in either view.
    if (views.size() < 2 || views[0].dots.size() < 13) continue;
    for (int v = 0; v < 2; ++v) {
      MarkerObservation m = views[v];
      m.dots.clear();
      for (std::size_t i = v; i < views[v].dots.size(); i += 2)
        m.dots.push_back(views[v].dots[i]);
      split.push_back(m);
    }
  }
  PoseEstimator estimator(default_cameras());
  Errors e;
  for (const MarkerPose& p : estimator.estimate(split)) {
    EXPECT_EQ(p.source, PoseSource::kMultiView);
    EXPECT_EQ(p.views_used, 2);
    for (const EstimatedDot& d : p.dots)
      EXPECT_EQ(d.views, 1);
    e.add(p, scene);
  }
  EXPECT_GT(e.poses, 10);
  EXPECT_LT(e.center_rms_mm(), 0.5);
}

TEST(PoseEstimator, OrderOfObservationsDoesNotMatter) {
  const testing::TruthScene scene = testing::truth_scene("cylinder", 7);
  testing::ObservationOptions o;
  o.noise_px = 0.2;
  std::vector<MarkerObservation> obs = testing::observations_from_truth(scene.truth, o);
  PoseEstimator estimator(default_cameras());
  const std::vector<MarkerPose> first(estimator.estimate(obs).begin(),
                                      estimator.estimate(obs).end());
  std::shuffle(obs.begin(), obs.end(), std::mt19937(9));
  const std::span<const MarkerPose> second = estimator.estimate(obs);
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(first[i].marker_id, second[i].marker_id);
    EXPECT_TRUE(first[i].world_T_marker.isApprox(second[i].world_T_marker, 1e-12));
  }
}

TEST(PoseEstimator, BadInputIsCountedNotFatal) {
  const testing::TruthScene scene = testing::truth_scene("flat", 8);
  const std::vector<MarkerObservation> good = testing::observations_from_truth(scene.truth);
  PoseEstimator estimator(default_cameras());
  EXPECT_TRUE(estimator.estimate({}).empty());

  std::vector<MarkerObservation> obs;
  MarkerObservation unknown_camera = good[0];
  unknown_camera.camera_index = 99;
  obs.push_back(unknown_camera);
  MarkerObservation all_nan = good[1];
  for (DotObservation& d : all_nan.dots)
    d.pixel_px.x() = std::nan("");
  obs.push_back(all_nan);
  MarkerObservation bad_identity = good[2];
  for (DotObservation& d : bad_identity.dots)
    d.bar = 7;
  obs.push_back(bad_identity);
  obs.push_back(good[3]);
  obs.push_back(good[3]);  // the same camera twice for one marker
  MarkerObservation line = good[4];
  std::erase_if(line.dots, [](const DotObservation& d) { return d.bar != 3; });
  obs.push_back(line);
  MarkerObservation infinite = good[5];
  for (DotObservation& d : infinite.dots)
    d.pixel_px *= 1e300;
  obs.push_back(infinite);
  const std::span<const MarkerPose> poses = estimator.estimate(obs);
  const EstimateStats& s = estimator.last_stats();
  EXPECT_EQ(s.observations, 7);
  EXPECT_EQ(s.bad_observations, 3);  // unknown camera, all NaN, no valid identity
  EXPECT_EQ(s.duplicate_views, 1);
  ASSERT_GE(poses.size(), 1u);
  EXPECT_EQ(std::count_if(poses.begin(), poses.end(),
                          [&](const MarkerPose& p) { return p.marker_id == good[3].marker_id; }),
            1);
  for (const MarkerPose& p : poses) {
    EXPECT_TRUE(p.world_T_marker.matrix().allFinite());
    EXPECT_NE(p.marker_id, line.marker_id);  // collinear dots: refused
  }
  EXPECT_GE(s.refused, 1);
}

TEST(PoseEstimator, RejectsBadOptions) {
  EXPECT_THROW(PoseEstimator({}), std::invalid_argument);
  EstimatorOptions o;
  o.single_view.min_dots = 3;
  EXPECT_THROW(PoseEstimator(default_cameras(), o), std::invalid_argument);
  o = {};
  o.max_view_rms_px = 0;
  EXPECT_THROW(PoseEstimator(default_cameras(), o), std::invalid_argument);
  o = {};
  o.multi_view_refine.max_iterations = -1;
  EXPECT_THROW(PoseEstimator(default_cameras(), o), std::invalid_argument);
  o = {};
  o.triangulation.min_ray_angle_rad = std::nan("");
  EXPECT_THROW(PoseEstimator(default_cameras(), o), std::invalid_argument);
}

}  // namespace
}  // namespace papertrack::estimation
