// The whole chain on rendered frames: the synthetic world drawn by sim::MeshRenderer for every
// camera of the default rig, vision::MarkerDetector, the detector bridge
// (papertrack::estimation_vision), the layout lookup (make_observations) and PoseEstimator,
// scored against the world's ground truth. The target: with all markers visible, marker
// centres <= 0.5 mm RMS.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>

#include "papertrack/estimation/from_detections.hpp"
#include "papertrack/estimation/pose_estimator.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "support/pose_truth.hpp"

namespace papertrack::estimation {
namespace {

using testing::default_cameras;
using testing::standard_layout;

struct Score {
  int poses = 0, multi_view = 0;
  double center_sq_mm = 0, center_max_mm = 0, angle_sq_deg = 0;
  double center_rms_mm() const { return std::sqrt(center_sq_mm / poses); }
  double angle_rms_deg() const { return std::sqrt(angle_sq_deg / poses); }
};

// Renders the scene in every camera, detects, estimates; one entry per estimated marker.
Score estimate_rendered(const char* scenario, std::uint32_t seed, sim::MeshRenderer& renderer,
                        std::vector<MarkerObservation>* observations = nullptr) {
  const testing::TruthScene scene = testing::truth_scene(scenario, seed);
  sim::FrameEffects effects;  // as bench/world_detection_accuracy.cpp
  effects.blur_sigma_px = 0.6;
  effects.noise_sigma_grey = 2.0;
  vision::MarkerDetector detector;
  std::vector<MarkerObservation> obs;
  for (std::size_t c = 0; c < default_cameras().size(); ++c) {
    const cv::Mat frame =
        renderer.render(scene.state, default_cameras()[c], effects, seed * 100 + std::uint32_t(c));
    for (MarkerObservation& m :
         make_observations(standard_layout(),
                           pixels_from_detections(c, detector.detect(vision::view_of(frame))))) {
      obs.push_back(std::move(m));
    }
  }
  PoseEstimator estimator(default_cameras());
  Score score;
  for (const MarkerPose& p : estimator.estimate(obs)) {
    const geometry::Pose3 truth =
        testing::true_world_T_marker(scene.state, *standard_layout().find(p.marker_id));
    const double e = (p.center_m() - truth.translation()).norm() * 1e3;
    const double a = testing::rotation_error_deg(p.world_T_marker.linear(), truth.linear());
    ++score.poses;
    score.multi_view += p.source == PoseSource::kMultiView;
    score.center_sq_mm += e * e;
    score.center_max_mm = std::max(score.center_max_mm, e);
    score.angle_sq_deg += a * a;
  }
  if (observations != nullptr) *observations = std::move(obs);
  return score;
}

TEST(PoseRendered, FlatSheetMarkerCentresWithinHalfAMillimetre) {
  sim::MeshRenderer renderer(standard_layout());
  for (const char* scenario : {"flat", "flipped"}) {
    for (std::uint32_t seed : {1u, 2u}) {
      const Score s = estimate_rendered(scenario, seed, renderer);
      std::cout << scenario << " seed " << seed << ": " << s.poses << " markers (" << s.multi_view
                << " multi-view), centre error RMS " << s.center_rms_mm() << " mm, max "
                << s.center_max_mm << " mm, angle RMS " << s.angle_rms_deg() << " deg\n";
      EXPECT_EQ(s.poses, 30) << scenario;
      EXPECT_EQ(s.multi_view, 30) << scenario;
      EXPECT_LE(s.center_rms_mm(), 0.5) << scenario;  // the target
      EXPECT_LE(s.center_rms_mm(), 0.1) << scenario;  // measured 0.008-0.009 mm: a regression
      EXPECT_LT(s.angle_rms_deg(), 2.0) << scenario;
    }
  }
}

TEST(PoseRendered, BridgeCarriesIdentitiesAndPaperPositions) {
  sim::MeshRenderer renderer(standard_layout());
  std::vector<MarkerObservation> obs;
  estimate_rendered("flat", 3, renderer, &obs);
  ASSERT_FALSE(obs.empty());
  for (const MarkerObservation& m : obs) {
    const markers::PlacedMarker* placed = standard_layout().find(m.marker_id);
    ASSERT_NE(placed, nullptr);
    EXPECT_EQ(m.center_paper_mm, Eigen::Vector2d(placed->center_mm.x, placed->center_mm.y));
    EXPECT_EQ(m.dots.size(), placed->dots.size());
    for (const DotObservation& d : m.dots) {
      bool found = false;
      for (const markers::PlacedDot& p : placed->dots) {
        if (p.bar == d.bar && p.index == d.index) {
          EXPECT_EQ(d.paper_mm, Eigen::Vector2d(p.center_mm.x, p.center_mm.y));
          found = true;
        }
      }
      EXPECT_TRUE(found);
    }
  }
  // A detection whose id the layout does not have is left out.
  vision::DetectedMarker stranger;
  stranger.id = 217;
  const std::vector<MarkerPixels> pixels = pixels_from_detections(0, {&stranger, 1});
  ASSERT_EQ(pixels.size(), 1u);
  EXPECT_EQ(pixels[0].marker_id, 217);
  EXPECT_FALSE(make_observation(standard_layout(), pixels[0]));
  EXPECT_TRUE(make_observations(standard_layout(), pixels).empty());
}

}  // namespace
}  // namespace papertrack::estimation
