// Triangulation of dots and absolute orientation, against the synthetic world on the default rig.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <random>

#include "papertrack/estimation/absolute_orientation.hpp"
#include "papertrack/estimation/triangulation.hpp"
#include "support/pose_truth.hpp"

namespace papertrack::estimation {
namespace {

using testing::default_cameras;

// Every dot of the scene with the pixels of the cameras that see it.
struct SeenDot {
  Eigen::Vector3d world_m;
  std::vector<CameraPixel> views;  // exact pixels
};

std::vector<SeenDot> seen_dots(const sim::FrameTruth& truth) {
  std::vector<SeenDot> out;
  for (std::size_t p = 0; p < truth.points.size(); ++p) {
    if (truth.points[p].kind != sim::TruthPointKind::kDot) continue;
    SeenDot dot{truth.points[p].world_m, {}};
    for (std::size_t c = 0; c < truth.cameras.size(); ++c) {
      if (truth.cameras[c].points[p].visible()) {
        dot.views.push_back({c, *default_cameras()[c].project(dot.world_m)});
      }
    }
    out.push_back(dot);
  }
  return out;
}

TEST(Triangulate, ExactPixelsGiveTheExactPoint) {
  int triangulated = 0;
  for (const char* scenario : {"flat", "cylinder", "hanging"}) {
    const testing::TruthScene scene = testing::truth_scene(scenario, 2);
    for (const SeenDot& dot : seen_dots(scene.truth)) {
      if (dot.views.size() < 2) continue;
      for (int iterations : {0, 3}) {
        const std::optional<TriangulatedPoint> point =
            triangulate(default_cameras(), dot.views, {.refine_iterations = iterations});
        ASSERT_TRUE(point) << scenario;
        EXPECT_LT((point->world_m - dot.world_m).norm(), 1e-9) << scenario;
        EXPECT_LT(point->rms_px, 1e-6);
        EXPECT_EQ(point->views, static_cast<int>(dot.views.size()));
      }
      ++triangulated;
    }
  }
  EXPECT_GT(triangulated, 1000);
}

TEST(Triangulate, NoisyPixels) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.2);
  double linear_sq = 0, refined_sq = 0;
  int n = 0;
  for (int seed = 1; seed <= 3; ++seed) {
    const testing::TruthScene scene = testing::truth_scene("flat", std::uint32_t(seed));
    for (SeenDot dot : seen_dots(scene.truth)) {
      if (dot.views.size() < 2) continue;
      for (CameraPixel& v : dot.views)
        v.pixel_px += Eigen::Vector2d(noise(rng), noise(rng));
      const auto linear = triangulate(default_cameras(), dot.views, {.refine_iterations = 0});
      const auto refined = triangulate(default_cameras(), dot.views, {.refine_iterations = 3});
      ASSERT_TRUE(linear && refined);
      // The refinement minimises the reprojection error: it never ends above the linear point.
      EXPECT_LE(refined->rms_px, linear->rms_px + 1e-12);
      linear_sq += (linear->world_m - dot.world_m).squaredNorm();
      refined_sq += (refined->world_m - dot.world_m).squaredNorm();
      ++n;
    }
  }
  const double linear_mm = std::sqrt(linear_sq / n) * 1e3,
               refined_mm = std::sqrt(refined_sq / n) * 1e3;
  std::cout << n << " dots, 0.2 px noise: linear " << linear_mm << " mm RMS, refined " << refined_mm
            << " mm RMS\n";
  EXPECT_LT(refined_mm, 0.45);
  EXPECT_LE(refined_mm, linear_mm * 1.001);
}

TEST(Triangulate, RefusesWhatGivesNoPoint) {
  const auto& cams = default_cameras();
  const Eigen::Vector3d x(0.05, -0.02, 0.01);
  const CameraPixel a{0, *cams[0].project(x)}, b{1, *cams[1].project(x)};
  ASSERT_TRUE(triangulate(cams, std::vector<CameraPixel>{a, b}));
  EXPECT_FALSE(triangulate(cams, std::vector<CameraPixel>{a}));
  EXPECT_FALSE(triangulate(cams, std::vector<CameraPixel>{a, {7, b.pixel_px}}));
  EXPECT_FALSE(triangulate(cams, std::vector<CameraPixel>{a, {1, {std::nan(""), 3.0}}}));
  EXPECT_FALSE(triangulate(cams, std::vector<CameraPixel>{a, a}));  // one ray twice: parallel
  // Lines that meet above the cameras: the point is behind them, whatever the pixels say.
  const Eigen::Vector3d above(0.0, 0.1, 1.5);
  auto towards = [&](std::size_t c) {
    const Eigen::Vector3d centre = cams[c].position_world();
    return CameraPixel{c, *cams[c].project(2 * centre - above)};
  };
  EXPECT_FALSE(triangulate(cams, std::vector<CameraPixel>{towards(0), towards(1)}));
}

geometry::Pose3 random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  geometry::Pose3 pose = geometry::Pose3::Identity();
  pose.linear() =
      Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return pose;
}

TEST(FitRigidTransform, RecoversPlanarAndSolidSets) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.02, 0.02);
  for (int trial = 0; trial < 40; ++trial) {
    const bool planar = trial % 2 == 0;
    std::vector<Eigen::Vector3d> from, to;
    const geometry::Pose3 truth = random_pose(rng);
    for (int i = 0; i < 12; ++i) {
      from.emplace_back(u(rng), u(rng), planar ? 0.0 : u(rng));
      to.push_back(truth * from.back());
    }
    const std::optional<geometry::Pose3> fit = fit_rigid_transform(from, to);
    ASSERT_TRUE(fit);
    EXPECT_LT((fit->matrix() - truth.matrix()).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_NEAR(fit->linear().determinant(), 1.0, 1e-12);
  }
}

TEST(FitRigidTransform, GivesARotationForAMirroredTarget) {
  // A reflected target has no rigid fit; the result must still be a proper rotation.
  std::vector<Eigen::Vector3d> from = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  std::vector<Eigen::Vector3d> to;
  for (const Eigen::Vector3d& p : from)
    to.emplace_back(p.x(), p.y(), -p.z());
  const std::optional<geometry::Pose3> fit = fit_rigid_transform(from, to);
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->linear().determinant(), 1.0, 1e-12);
  EXPECT_TRUE(geometry::is_rotation(fit->linear()));
}

TEST(FitRigidTransform, RefusesCollinearTooFewAndMismatched) {
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {-1, -1, -1}};
  EXPECT_FALSE(fit_rigid_transform(line, line));
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_FALSE(fit_rigid_transform(two, two));
  const std::vector<Eigen::Vector3d> three = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_TRUE(fit_rigid_transform(three, three));
  EXPECT_FALSE(fit_rigid_transform(three, two));
}

}  // namespace
}  // namespace papertrack::estimation
