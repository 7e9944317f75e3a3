// Single-view marker pose: homography DLT, its decomposition, refinement (our Gauss-Newton and
// Ceres), degenerate markers, against the synthetic world's ground truth on the default rig.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <random>

#include "papertrack/estimation/planar_pose.hpp"
#include "support/pose_truth.hpp"

namespace papertrack::estimation {
namespace {

using testing::default_cameras;
using testing::rotation_error_deg;
using testing::standard_layout;

geometry::Pose3 random_pose_in_front(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
  geometry::Pose3 pose = geometry::Pose3::Identity();
  // Tilted by up to ~60 degrees from facing the camera (plane normal along -z).
  pose.linear() = Eigen::AngleAxisd(1.0 * u(rng), axis).toRotationMatrix() *
                  Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 0.9 + 0.2 * u(rng));
  return pose;
}

TEST(FitHomography, ExactOnExactCorrespondences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix3d h;
    h << 1 + 0.3 * u(rng), 0.3 * u(rng), 0.5 * u(rng), 0.3 * u(rng), 1 + 0.3 * u(rng), 0.5 * u(rng),
        0.2 * u(rng), 0.2 * u(rng), 1;
    std::vector<Eigen::Vector2d> plane, image;
    for (int i = 0; i < 12; ++i) {
      const Eigen::Vector2d p(0.02 * u(rng), 0.02 * u(rng));
      plane.push_back(p);
      image.push_back((h * p.homogeneous()).hnormalized());
    }
    const std::optional<Eigen::Matrix3d> fit = fit_homography(plane, image);
    ASSERT_TRUE(fit);
    const Eigen::Matrix3d scaled = *fit / (*fit)(2, 2);
    EXPECT_LT((scaled - h).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
  }
}

TEST(FitHomography, RefusesTooFewMismatchedOrCollinearPoints) {
  const std::vector<Eigen::Vector2d> three = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_FALSE(fit_homography(three, three));
  const std::vector<Eigen::Vector2d> four = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  EXPECT_FALSE(fit_homography(four, three));
  const std::vector<Eigen::Vector2d> line = {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {5, 5}};
  EXPECT_FALSE(fit_homography(line, line));
  EXPECT_TRUE(fit_homography(four, four));
}

TEST(PoseFromHomography, RecoversThePoseAtAnyScaleAndSign) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> scale(0.1, 10.0);
  for (int trial = 0; trial < 50; ++trial) {
    const geometry::Pose3 pose = random_pose_in_front(rng);
    Eigen::Matrix3d h;
    h.col(0) = pose.linear().col(0);
    h.col(1) = pose.linear().col(1);
    h.col(2) = pose.translation();
    const double s = (trial % 2 ? -1.0 : 1.0) * scale(rng);
    const std::optional<geometry::Pose3> found = pose_from_homography(s * h);
    ASSERT_TRUE(found);
    EXPECT_LT((found->matrix() - pose.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_FALSE(pose_from_homography(Eigen::Matrix3d::Zero()));
  Eigen::Matrix3d edge_on = Eigen::Matrix3d::Identity();
  edge_on.col(1) = edge_on.col(0);  // both plane axes image along one direction
  EXPECT_FALSE(pose_from_homography(edge_on));
}

TEST(SupportsHomography, NeedsFourPointsNotAllButOneOnALine) {
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_TRUE(supports_homography(square, 0.01));
  const std::vector<Eigen::Vector2d> three_on_a_line = {{0, 0}, {1, 0}, {2, 0}, {1, 1}};
  EXPECT_FALSE(supports_homography(three_on_a_line, 0.01));
  const std::vector<Eigen::Vector2d> two_lines = {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {1, 1}, {2, 1}};
  EXPECT_TRUE(supports_homography(two_lines, 0.01));
  EXPECT_FALSE(supports_homography(std::span(square).first(3), 0.01));
}

TEST(LineFitRms, DistanceFromTheBestLine) {
  const std::vector<Eigen::Vector2d> line = {{0, 1}, {1, 3}, {2, 5}, {-4, -7}};
  EXPECT_NEAR(line_fit_rms(line), 0.0, 1e-7);
  const std::vector<Eigen::Vector2d> square = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
  EXPECT_NEAR(line_fit_rms(square), 1.0, 1e-12);
  const std::vector<Eigen::Vector2d> strip = {{-5, 0.5}, {5, -0.5}, {-5, -0.5}, {5, 0.5}};
  EXPECT_NEAR(line_fit_rms(strip), 0.5, 1e-12);
}

struct PoseErrors {
  int poses = 0;
  double position_sq_mm = 0, angle_sq_deg = 0, position_max_mm = 0, angle_max_deg = 0;
  double position_rms_mm() const { return std::sqrt(position_sq_mm / poses); }
  double angle_rms_deg() const { return std::sqrt(angle_sq_deg / poses); }
  void add(const geometry::Pose3& estimate, const geometry::Pose3& truth) {
    const double p = (estimate.translation() - truth.translation()).norm() * 1e3;
    const double a = rotation_error_deg(estimate.linear(), truth.linear());
    ++poses;
    position_sq_mm += p * p;
    angle_sq_deg += a * a;
    position_max_mm = std::max(position_max_mm, p);
    angle_max_deg = std::max(angle_max_deg, a);
  }
};

// Single-view poses of every fully visible marker in every camera, flat sheets of `seeds`.
PoseErrors single_view_errors(const char* scenario, int seeds, double noise_px,
                              const PlanarPoseOptions& options) {
  PoseErrors errors;
  for (int seed = 1; seed <= seeds; ++seed) {
    const testing::TruthScene scene = testing::truth_scene(scenario, std::uint32_t(seed));
    testing::ObservationOptions o;
    o.noise_px = noise_px;
    o.seed = std::uint32_t(100 + seed);
    for (const MarkerObservation& obs : testing::observations_from_truth(scene.truth, o)) {
      const ViewPose pose = estimate_view_pose(default_cameras()[obs.camera_index], obs, options);
      EXPECT_TRUE(pose.ok()) << to_string(pose.status);
      if (!pose.ok()) continue;
      errors.add(pose.world_T_marker,
                 testing::true_world_T_marker(scene.state, *standard_layout().find(obs.marker_id)));
    }
  }
  return errors;
}

TEST(EstimateViewPose, ExactPixelsGiveTheExactPose) {
  for (ClosedForm closed_form : {ClosedForm::kPlanarJacobian, ClosedForm::kHomographyColumns}) {
    for (RefineMethod method :
         {RefineMethod::kNone, RefineMethod::kGaussNewton, RefineMethod::kCeres}) {
      PlanarPoseOptions options;
      options.closed_form = closed_form;
      options.refine.method = method;
      for (const char* scenario : {"flat", "flipped"}) {
        const PoseErrors e = single_view_errors(scenario, 2, 0.0, options);
        EXPECT_GT(e.poses, 100);
        EXPECT_LT(e.position_max_mm, 1e-6)
            << scenario << " " << to_string(closed_form) << " " << to_string(method);
        EXPECT_LT(e.angle_max_deg, 1e-6)
            << scenario << " " << to_string(closed_form) << " " << to_string(method);
      }
    }
  }
}

TEST(EstimateViewPose, NoisyPixelsOnFlatSheets) {
  // Markers are 51-84 px tall on the default rig; the detector's dots are off by 0.01-0.12 px
  // (docs/accuracy.md).
  PlanarPoseOptions columns;
  columns.closed_form = ClosedForm::kHomographyColumns;
  columns.max_residual_rms_px = 1e9;  // measure it, however poor
  PlanarPoseOptions columns_raw = columns;
  columns_raw.refine.method = RefineMethod::kNone;
  PlanarPoseOptions jacobian_raw;
  jacobian_raw.refine.method = RefineMethod::kNone;
  PlanarPoseOptions ceres;
  ceres.refine.method = RefineMethod::kCeres;
  for (double noise_px : {0.05, 0.2}) {
    const PoseErrors c_raw = single_view_errors("flat", 4, noise_px, columns_raw);
    const PoseErrors c_refined = single_view_errors("flat", 4, noise_px, columns);
    const PoseErrors j_raw = single_view_errors("flat", 4, noise_px, jacobian_raw);
    const PoseErrors refined = single_view_errors("flat", 4, noise_px, PlanarPoseOptions{});
    const PoseErrors with_ceres = single_view_errors("flat", 4, noise_px, ceres);
    std::cout << "single view, " << noise_px << " px noise, " << refined.poses
              << " poses, position mm / angle deg RMS (max):\n  columns      "
              << c_raw.position_rms_mm() << " / " << c_raw.angle_rms_deg() << " ("
              << c_raw.position_max_mm << " / " << c_raw.angle_max_deg << "), refined "
              << c_refined.position_rms_mm() << " / " << c_refined.angle_rms_deg() << " ("
              << c_refined.position_max_mm << " / " << c_refined.angle_max_deg << ")\n"
              << "  jacobian     " << j_raw.position_rms_mm() << " / " << j_raw.angle_rms_deg()
              << " (" << j_raw.position_max_mm << " / " << j_raw.angle_max_deg << "), refined "
              << refined.position_rms_mm() << " / " << refined.angle_rms_deg() << " ("
              << refined.position_max_mm << " / " << refined.angle_max_deg << ")\n"
              << "  ceres        " << with_ceres.position_rms_mm() << " / "
              << with_ceres.angle_rms_deg() << "\n";
    // The paper's decomposition is far off before refinement; the Jacobian's is not.
    EXPECT_LT(j_raw.position_rms_mm(), 0.25 * c_raw.position_rms_mm());
    EXPECT_LE(refined.position_rms_mm(), c_refined.position_rms_mm());
    EXPECT_LT(refined.position_rms_mm(), noise_px * 30);  // ~1 mm at 0.05 px, ~4 mm at 0.2 px
    // Both solvers find the same minima.
    EXPECT_NEAR(with_ceres.position_rms_mm(), refined.position_rms_mm(),
                0.01 * refined.position_rms_mm());
  }
}

TEST(EstimateViewPose, GaussNewtonAndCeresAgreePerPose) {
  const testing::TruthScene scene = testing::truth_scene("cylinder", 3);
  testing::ObservationOptions o;
  o.noise_px = 0.3;
  PlanarPoseOptions gn, ceres;
  gn.refine.max_iterations = 50;
  ceres.refine.method = RefineMethod::kCeres;
  ceres.refine.max_iterations = 50;
  int compared = 0;
  for (const MarkerObservation& obs : testing::observations_from_truth(scene.truth, o)) {
    const geometry::PinholeCamera& camera = default_cameras()[obs.camera_index];
    const ViewPose a = estimate_view_pose(camera, obs, gn);
    const ViewPose b = estimate_view_pose(camera, obs, ceres);
    ASSERT_TRUE(a.ok() && b.ok());
    // The cost is very flat along the marker's tilt: compare the fits, then the poses loosely.
    EXPECT_NEAR(a.residual_rms_px, b.residual_rms_px, 1e-6);
    EXPECT_LT((a.world_T_marker.translation() - b.world_T_marker.translation()).norm(), 1e-5);
    EXPECT_LT(rotation_error_deg(a.world_T_marker.linear(), b.world_T_marker.linear()), 1e-3);
    ++compared;
  }
  EXPECT_GT(compared, 50);
}

TEST(EstimateViewPose, HuberLossResistsOneWrongDot) {
  // How far the fitted pose images the good dots from their exact pixels, with one dot of each
  // observation moved by 7.2 px.
  const testing::TruthScene scene = testing::truth_scene("flat", 5);
  testing::ObservationOptions noisy;
  noisy.noise_px = 0.05;
  const std::vector<MarkerObservation> exact = testing::observations_from_truth(scene.truth);
  std::vector<MarkerObservation> observed = testing::observations_from_truth(scene.truth, noisy);
  ASSERT_EQ(exact.size(), observed.size());
  PlanarPoseOptions robust, plain;
  plain.refine.huber_px = 0;
  double robust_sq = 0, plain_sq = 0;
  int dots = 0;
  for (std::size_t k = 0; k < observed.size(); ++k) {
    const std::size_t wrong = observed[k].dots.size() / 2;
    observed[k].dots[wrong].pixel_px += Eigen::Vector2d(6.0, -4.0);
    const geometry::PinholeCamera& camera = default_cameras()[observed[k].camera_index];
    const ViewPose a = estimate_view_pose(camera, observed[k], robust);
    const ViewPose b = estimate_view_pose(camera, observed[k], plain);
    ASSERT_TRUE(a.ok() && b.ok());
    for (std::size_t i = 0; i < exact[k].dots.size(); ++i) {
      if (i == wrong) continue;
      const DotObservation& d = exact[k].dots[i];
      const Eigen::Vector3d model = marker_point_m(d.paper_mm, exact[k].center_paper_mm);
      robust_sq += (*camera.project(a.world_T_marker * model) - d.pixel_px).squaredNorm();
      plain_sq += (*camera.project(b.world_T_marker * model) - d.pixel_px).squaredNorm();
      ++dots;
    }
  }
  const double robust_rms = std::sqrt(robust_sq / dots), plain_rms = std::sqrt(plain_sq / dots);
  std::cout << "one dot off by 7.2 px, good dots from their exact pixels: Huber " << robust_rms
            << " px, least squares " << plain_rms << " px\n";
  EXPECT_LT(robust_rms, 0.5 * plain_rms);
}

TEST(EstimateViewPose, RefusesCollinearAndTooFewDots) {
  const testing::TruthScene scene = testing::truth_scene("flat", 1);
  const MarkerObservation full = testing::observations_from_truth(scene.truth).front();
  const geometry::PinholeCamera& camera = default_cameras()[full.camera_index];
  ASSERT_TRUE(estimate_view_pose(camera, full).ok());

  MarkerObservation one_bar = full;  // the dots of the bottom bar only: a line
  std::erase_if(one_bar.dots, [](const DotObservation& d) { return d.bar != 3; });
  ASSERT_GE(one_bar.dots.size(), 4u);
  EXPECT_EQ(estimate_view_pose(camera, one_bar).status, PoseStatus::kCollinearDots);

  // Four dots, three of them on one bar: no homography.
  MarkerObservation four = full;
  four.dots.clear();
  int on_bar3 = 0;
  for (const DotObservation& d : full.dots) {
    if ((d.bar == 3 && on_bar3++ < 3) || (d.bar == 0 && d.index == 0)) four.dots.push_back(d);
  }
  ASSERT_EQ(four.dots.size(), 4u);
  EXPECT_EQ(estimate_view_pose(camera, four).status, PoseStatus::kCollinearDots);

  MarkerObservation three = full;
  three.dots.resize(3);
  EXPECT_EQ(estimate_view_pose(camera, three).status, PoseStatus::kTooFewDots);

  MarkerObservation with_nan = full;  // a NaN pixel is left out, the rest still give the pose
  with_nan.dots[0].pixel_px.x() = std::nan("");
  const ViewPose pose = estimate_view_pose(camera, with_nan);
  EXPECT_TRUE(pose.ok());
  EXPECT_EQ(pose.dot_count, static_cast<int>(full.dots.size()) - 1);

  MarkerObservation all_nan = full;
  for (DotObservation& d : all_nan.dots)
    d.pixel_px.y() = std::nan("");
  EXPECT_EQ(estimate_view_pose(camera, all_nan).status, PoseStatus::kTooFewDots);
}

TEST(MakeObservation, LooksUpPaperPositionsAndSkipsUnknownDots) {
  const markers::PlacedMarker& marker = standard_layout().markers()[7];
  std::vector<DotPixel> dots;
  for (const markers::PlacedDot& d : marker.dots)
    dots.push_back({d.bar, d.index, {1.0, 2.0}});
  dots.push_back({0, 4, {3.0, 4.0}});  // bar 0 of the marker has fewer than 5 dots
  dots.push_back({9, 0, {3.0, 4.0}});  // no such bar
  dots.push_back({1, 0, {std::nan(""), 4.0}});
  ASSERT_LT(marker.code.counts[0], 5);
  const std::optional<MarkerObservation> obs =
      make_observation(standard_layout(), {2, marker.id, dots});
  ASSERT_TRUE(obs);
  EXPECT_EQ(obs->camera_index, 2u);
  EXPECT_EQ(obs->marker_id, marker.id);
  EXPECT_EQ(obs->center_paper_mm, Eigen::Vector2d(marker.center_mm.x, marker.center_mm.y));
  ASSERT_EQ(obs->dots.size(), marker.dots.size());
  for (std::size_t i = 0; i < marker.dots.size(); ++i) {
    EXPECT_EQ(obs->dots[i].paper_mm,
              Eigen::Vector2d(marker.dots[i].center_mm.x, marker.dots[i].center_mm.y));
  }
  EXPECT_FALSE(make_observation(standard_layout(), {0, 217, dots}));  // not a valid id
}

}  // namespace
}  // namespace papertrack::estimation
