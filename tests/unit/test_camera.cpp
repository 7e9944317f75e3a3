// PinholeCamera against OpenCV: projection (cv::projectPoints), undistortion
// (cv::undistortPoints), Rodrigues vectors (cv::Rodrigues), plus the camera's own contracts.
#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "papertrack/geometry/camera.hpp"

namespace papertrack::geometry {
namespace {

double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  const Eigen::Vector3d axis =
      Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)).normalized();
  return Eigen::AngleAxisd(uniform(rng, 0, std::numbers::pi), axis).toRotationMatrix();
}

// A camera with moderate random distortion (the range real lenses of this FOV show).
PinholeCamera random_camera(std::mt19937& rng) {
  CameraIntrinsics k;
  k.width_px = 1280;
  k.height_px = 960;
  k.fx = uniform(rng, 900, 1500);
  k.fy = k.fx * uniform(rng, 0.995, 1.005);
  k.cx = 639.5 + uniform(rng, -20, 20);
  k.cy = 479.5 + uniform(rng, -20, 20);
  k.distortion = {uniform(rng, -0.15, 0.05), uniform(rng, -0.05, 0.05), uniform(rng, -1e-3, 1e-3),
                  uniform(rng, -1e-3, 1e-3), uniform(rng, -0.02, 0.02)};
  Pose3 world_T_camera = Pose3::Identity();
  world_T_camera.linear() = random_rotation(rng);
  world_T_camera.translation() =
      Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, 0, 2));
  return PinholeCamera("cam", k, world_T_camera);
}

cv::Mat camera_matrix_cv(const CameraIntrinsics& k) {
  return (cv::Mat_<double>(3, 3) << k.fx, k.skew, k.cx, 0, k.fy, k.cy, 0, 0, 1);
}

cv::Mat distortion_cv(const CameraIntrinsics& k) {
  const Distortion& d = k.distortion;
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

// A world point in front of the camera whose undistorted normalised coordinates are
// within +-extent.
Eigen::Vector3d random_point_in_view(std::mt19937& rng, const PinholeCamera& camera,
                                     double extent) {
  const double depth = uniform(rng, 0.3, 3.0);
  const Eigen::Vector3d in_camera(uniform(rng, -extent, extent) * depth,
                                  uniform(rng, -extent, extent) * depth, depth);
  return camera.world_T_camera() * in_camera;
}

TEST(PinholeCamera, ProjectionMatchesCvProjectPoints) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const PinholeCamera camera = random_camera(rng);
    std::vector<cv::Point3d> points;
    std::vector<Eigen::Vector3d> points_world;
    for (int i = 0; i < 40; ++i) {
      points_world.push_back(random_point_in_view(rng, camera, 0.7));
      const Eigen::Vector3d& p = points_world.back();
      points.emplace_back(p.x(), p.y(), p.z());
    }
    const Eigen::Matrix3d r = camera.camera_T_world().linear();
    const Eigen::Vector3d t = camera.camera_T_world().translation();
    cv::Mat r_cv(3, 3, CV_64F), rvec, tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j)
        r_cv.at<double>(i, j) = r(i, j);
    }
    cv::Rodrigues(r_cv, rvec);
    std::vector<cv::Point2d> expected;
    cv::projectPoints(points, rvec, tvec, camera_matrix_cv(camera.intrinsics()),
                      distortion_cv(camera.intrinsics()), expected);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto pixel = camera.project(points_world[i]);
      ASSERT_TRUE(pixel.has_value());
      EXPECT_NEAR(pixel->x(), expected[i].x, 1e-8) << "trial " << trial << " point " << i;
      EXPECT_NEAR(pixel->y(), expected[i].y, 1e-8) << "trial " << trial << " point " << i;
    }
  }
}

TEST(PinholeCamera, NothingBehindTheCamera) {
  std::mt19937 rng(2);
  const PinholeCamera camera = random_camera(rng);
  const Pose3& w = camera.world_T_camera();
  EXPECT_FALSE(camera.project(w * Eigen::Vector3d(0.1, 0.2, -1.0)).has_value());
  EXPECT_FALSE(camera.project_from_camera({0.1, 0.2, 0.0}).has_value());
  EXPECT_FALSE(camera.project_from_camera({0.0, 0.0, -1e-9}).has_value());
  EXPECT_TRUE(camera.project(w * Eigen::Vector3d(0.1, 0.2, 1e-3)).has_value());
  EXPECT_FALSE(camera.sees(w * Eigen::Vector3d(0.0, 0.0, -1.0)));
}

TEST(PinholeCamera, SkewEntersAsTheCameraMatrixDoes) {
  CameraIntrinsics k;
  k.fx = 1000;
  k.fy = 1010;
  k.cx = 640;
  k.cy = 480;
  k.skew = 3.5;
  k.width_px = 1280;
  k.height_px = 960;
  const PinholeCamera camera("skewed", k, Pose3::Identity());
  const Eigen::Vector3d p(0.2, -0.1, 1.5);
  const Eigen::Vector3d expected = k.camera_matrix() * (p / p.z());
  const auto pixel = camera.project(p);
  ASSERT_TRUE(pixel.has_value());
  EXPECT_NEAR(pixel->x(), expected.x(), 1e-12);
  EXPECT_NEAR(pixel->y(), expected.y(), 1e-12);
  const Eigen::Vector2d back = camera.undistort(*pixel);
  EXPECT_NEAR(back.x(), p.x() / p.z(), 1e-14);
  EXPECT_NEAR(back.y(), p.y() / p.z(), 1e-14);
}

TEST(PinholeCamera, UndistortInvertsProjection) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const PinholeCamera camera = random_camera(rng);
    for (int i = 0; i < 40; ++i) {
      const Eigen::Vector2d normalized(uniform(rng, -0.7, 0.7), uniform(rng, -0.55, 0.55));
      const Eigen::Vector2d pixel = camera.distort_and_scale(normalized);
      const Eigen::Vector2d back = camera.undistort(pixel);
      EXPECT_NEAR(back.x(), normalized.x(), 1e-12) << "trial " << trial;
      EXPECT_NEAR(back.y(), normalized.y(), 1e-12) << "trial " << trial;
    }
  }
}

// Largest difference between our undistortion and cv::undistortPoints over a 9 x 9 grid of
// pixels spanning `extent` (1: the whole image, corners included) of the image around its centre.
double worst_vs_opencv(const PinholeCamera& camera, const cv::TermCriteria* criteria,
                       double extent = 1.0) {
  std::vector<cv::Point2d> pixels;
  const double w = camera.width_px(), h = camera.height_px();
  for (int i = 0; i <= 8; ++i) {
    for (int j = 0; j <= 8; ++j) {
      pixels.emplace_back(-0.5 + w / 2 + extent * w * (j / 8.0 - 0.5),
                          -0.5 + h / 2 + extent * h * (i / 8.0 - 0.5));
    }
  }
  const cv::Mat k = camera_matrix_cv(camera.intrinsics());
  const cv::Mat d = distortion_cv(camera.intrinsics());
  std::vector<cv::Point2d> theirs;
  if (criteria != nullptr) {
    cv::undistortPoints(pixels, theirs, k, d, cv::noArray(), cv::noArray(), *criteria);
  } else {
    cv::undistortPoints(pixels, theirs, k, d);
  }
  double worst = 0.0;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector2d ours = camera.undistort({pixels[i].x, pixels[i].y});
    worst = std::max({worst, std::abs(ours.x() - theirs[i].x), std::abs(ours.y() - theirs[i].y)});
  }
  return worst;
}

TEST(PinholeCamera, UndistortMatchesCvUndistortPointsForModerateDistortion) {
  // The distortion of the lenses the default rig assumes (k1 -0.05..-0.1, small k2, p ~ 1e-4),
  // with OpenCV's default criteria (5 fixed-point iterations). OpenCV's truncation error grows
  // towards the corners, so: 1e-6 (normalised) over the central 80 % of the image, and a few 1e-6
  // (~0.005 px) out to the corners.
  std::mt19937 rng(4);
  double worst = 0.0, worst_inner = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    CameraIntrinsics k = random_camera(rng).intrinsics();
    k.fx = uniform(rng, 1100, 1400);
    k.fy = k.fx;
    k.distortion = {uniform(rng, -0.1, -0.05), uniform(rng, -0.02, 0.05), uniform(rng, -3e-4, 3e-4),
                    uniform(rng, -3e-4, 3e-4), 0.0};
    const PinholeCamera camera("cam", k, Pose3::Identity());
    worst = std::max(worst, worst_vs_opencv(camera, nullptr));
    worst_inner = std::max(worst_inner, worst_vs_opencv(camera, nullptr, 0.8));
  }
  EXPECT_LT(worst_inner, 1e-6);
  EXPECT_LT(worst, 5e-6);
  std::ostringstream figures;
  figures << std::scientific << std::setprecision(2) << "inner " << worst_inner << ", whole image "
          << worst;
  RecordProperty("worst_vs_default_undistortPoints", figures.str());
}

TEST(PinholeCamera, UndistortMatchesConvergedCvUndistortPoints) {
  // Stronger random distortion, where OpenCV's 5 default iterations stop short (differences up
  // to ~1e-4 at the corners): run to convergence, the two agree to rounding.
  std::mt19937 rng(5);
  const cv::TermCriteria converge(cv::TermCriteria::COUNT, 300, 0);
  for (int trial = 0; trial < 20; ++trial) {
    EXPECT_LT(worst_vs_opencv(random_camera(rng), &converge), 1e-12) << "trial " << trial;
  }
}

TEST(PinholeCamera, BackProjectedRayPassesThroughThePoint) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const PinholeCamera camera = random_camera(rng);
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d p = random_point_in_view(rng, camera, 0.6);
      const Ray3 ray = camera.back_project(*camera.project(p));
      EXPECT_NEAR(ray.direction.norm(), 1.0, 1e-14);
      EXPECT_LT((ray.origin - camera.position_world()).norm(), 1e-15);
      const double s = (p - ray.origin).dot(ray.direction);
      EXPECT_GT(s, 0.0);
      EXPECT_LT((ray.at(s) - p).norm(), 1e-9 * s);
    }
  }
}

// A distortion-free lens of focal length f_px with the principal point at the image centre.
CameraIntrinsics ideal_intrinsics(double f_px, int width_px, int height_px) {
  CameraIntrinsics k;
  k.fx = k.fy = f_px;
  k.cx = 0.5 * (width_px - 1);
  k.cy = 0.5 * (height_px - 1);
  k.width_px = width_px;
  k.height_px = height_px;
  return k;
}

TEST(PinholeCamera, ImageBoundsFollowThePixelCentreConvention) {
  const CameraIntrinsics k = ideal_intrinsics(1000, 640, 480);
  const PinholeCamera camera("cam", k, Pose3::Identity());
  EXPECT_TRUE(camera.is_in_image({-0.5, -0.5}));
  EXPECT_TRUE(camera.is_in_image({639.5, 479.5}));
  EXPECT_FALSE(camera.is_in_image({-0.501, 10}));
  EXPECT_FALSE(camera.is_in_image({10, 479.501}));
  EXPECT_FALSE(camera.is_in_image({639.6, 10}));
  EXPECT_TRUE(camera.is_in_image({1.5, 1.5}, 2.0));
  EXPECT_FALSE(camera.is_in_image({1.4, 100}, 2.0));
  EXPECT_FALSE(camera.is_in_image({100, 477.6}, 2.0));
  EXPECT_NEAR(k.horizontal_fov_rad(), 2 * std::atan(320.0 / 1000), 1e-15);
  EXPECT_NEAR(k.vertical_fov_rad(), 2 * std::atan(240.0 / 1000), 1e-15);
}

TEST(PinholeCamera, PointsBeyondTheMonotonicRadiusAreNotSeen) {
  CameraIntrinsics k;
  k.fx = k.fy = 1000;
  k.cx = 639.5;
  k.cy = 479.5;
  k.width_px = 1280;
  k.height_px = 960;
  k.distortion.k1 = -0.2;  // r (1 - 0.2 r^2) peaks at r = 1/sqrt(0.6)
  const PinholeCamera camera("cam", k, Pose3::Identity());
  EXPECT_NEAR(camera.max_monotonic_radius(), 1 / std::sqrt(0.6), 1e-9);
  // 65.6 degrees off axis, yet the distortion polynomial folds it back to the image centre.
  const Eigen::Vector3d folded(2.2, 0.0, 1.0);
  const auto pixel = camera.project(folded);
  ASSERT_TRUE(pixel.has_value());
  EXPECT_TRUE(camera.is_in_image(*pixel));
  EXPECT_FALSE(camera.sees(folded));
  EXPECT_TRUE(camera.sees({0.3, 0.2, 1.0}));

  k.distortion.k1 = 0.0;
  EXPECT_TRUE(std::isinf(PinholeCamera("ideal", k, Pose3::Identity()).max_monotonic_radius()));
}

TEST(PinholeCamera, RejectsInvalidParameters) {
  CameraIntrinsics good;
  good.fx = good.fy = 1000;
  good.cx = 639.5;
  good.cy = 479.5;
  good.width_px = 1280;
  good.height_px = 960;
  EXPECT_NO_THROW(PinholeCamera("cam", good, Pose3::Identity()));
  EXPECT_THROW(PinholeCamera("", good, Pose3::Identity()), std::invalid_argument);
  CameraIntrinsics k = good;
  k.fx = 0;
  EXPECT_THROW(PinholeCamera("cam", k, Pose3::Identity()), std::invalid_argument);
  k = good;
  k.fy = -1;
  EXPECT_THROW(PinholeCamera("cam", k, Pose3::Identity()), std::invalid_argument);
  k = good;
  k.distortion.k2 = std::nan("");
  EXPECT_THROW(PinholeCamera("cam", k, Pose3::Identity()), std::invalid_argument);
  k = good;
  k.height_px = 0;
  EXPECT_THROW(PinholeCamera("cam", k, Pose3::Identity()), std::invalid_argument);
  Pose3 sheared = Pose3::Identity();
  sheared.linear()(0, 1) = 0.01;
  EXPECT_THROW(PinholeCamera("cam", good, sheared), std::invalid_argument);
  Pose3 mirrored = Pose3::Identity();
  mirrored.linear()(2, 2) = -1;
  EXPECT_THROW(PinholeCamera("cam", good, mirrored), std::invalid_argument);
  EXPECT_THROW(PinholeCamera("cam", good, Pose3::Identity(), -15.0), std::invalid_argument);
}

TEST(Rotations, RodriguesMatchesOpenCV) {
  std::mt19937 rng(6);
  std::vector<Eigen::Matrix3d> rotations = {Eigen::Matrix3d::Identity()};
  for (int i = 0; i < 50; ++i)
    rotations.push_back(random_rotation(rng));
  // Near the half turn, where the axis is recovered differently.
  rotations.push_back(
      Eigen::AngleAxisd(std::numbers::pi - 1e-7, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix());
  for (const Eigen::Matrix3d& r : rotations) {
    cv::Mat r_cv(3, 3, CV_64F), rvec;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j)
        r_cv.at<double>(i, j) = r(i, j);
    }
    cv::Rodrigues(r_cv, rvec);
    const Eigen::Vector3d ours = rodrigues_from_rotation(r);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(ours(i), rvec.at<double>(i), 1e-6);
    const Eigen::Matrix3d back = rotation_from_rodrigues(ours);
    EXPECT_LT((back - r).cwiseAbs().maxCoeff(), 1e-12);

    cv::Mat r_from_cv;
    cv::Rodrigues(rvec, r_from_cv);
    const Eigen::Matrix3d ours_from_cv =
        rotation_from_rodrigues({rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2)});
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(ours_from_cv(i, j), r_from_cv.at<double>(i, j), 1e-12);
    }
  }
  EXPECT_TRUE(is_rotation(rotations[1]));
  EXPECT_FALSE(is_rotation(-rotations[1]));
}

TEST(LookAt, AimsTheOpticalAxisAndKeepsTheImageUpright) {
  const Eigen::Vector3d position(0.3, -0.6, 0.9), target(0.05, 0.1, 0.0);
  const Pose3 world_T_camera = look_at(position, target, Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(is_rotation(world_T_camera.linear(), 1e-12));
  CameraIntrinsics k;
  k.fx = k.fy = 1200;
  k.cx = 639.5;
  k.cy = 479.5;
  k.width_px = 1280;
  k.height_px = 960;
  k.distortion = {-0.08, 0.01, 0, 0, 0};  // radial only: the image's vertical axis stays straight
  const PinholeCamera camera("cam", k, world_T_camera);
  const auto centre = camera.project(target);
  ASSERT_TRUE(centre.has_value());
  EXPECT_NEAR(centre->x(), k.cx, 1e-9);
  EXPECT_NEAR(centre->y(), k.cy, 1e-9);
  // A point above the target appears above it in the image (smaller v), not beside it.
  const auto above = camera.project(target + Eigen::Vector3d(0, 0, 0.05));
  ASSERT_TRUE(above.has_value());
  EXPECT_LT(above->y(), centre->y() - 10);
  EXPECT_NEAR(above->x(), centre->x(), 1e-9);
  EXPECT_THROW(look_at(position, position, Eigen::Vector3d::UnitZ()), std::invalid_argument);
  EXPECT_THROW(look_at(position, position - Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()),
               std::invalid_argument);
}

// Issue 15: the thin-lens defocus disc. Focused on the table by default (where the optical axis
// meets z = 0), sharp there, growing with the distance from it on either side.
TEST(PinholeCamera, DefocusDiscOfTheThinLens) {
  const PinholeCamera down("cam0", ideal_intrinsics(1400, 1280, 960),
                           look_at({0, 0, 0.85}, {0, 0, 0}, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(down.focus_distance_m(), 0.85, 1e-12);
  EXPECT_NEAR(down.defocus_radius_px(0.85), 0.0, 1e-12);
  // f = 1400 x 3.75 um = 5.25 mm, aperture f/2 = 2.625 mm; a point 20 cm nearer:
  // c = A f |1/s - 1/d| / (1 - f/s), radius c / 2 / pitch.
  const double f = 5.25e-3, a = f / 2, s = 0.85, d = 0.65;
  const double expected = 0.5 * a * f * std::abs(1 / s - 1 / d) / (1 - f / s) / 3.75e-6;
  EXPECT_NEAR(down.defocus_radius_px(d), expected, 1e-9);
  EXPECT_GT(down.defocus_radius_px(0.55), down.defocus_radius_px(0.65));
  EXPECT_GT(down.defocus_radius_px(1.2), 0.0);
  PinholeCamera stopped_down = down;
  stopped_down.set_optics({0.01, 8.0, 3.75, 0.0});  // f/8: a quarter of the disc
  EXPECT_NEAR(stopped_down.defocus_radius_px(d), expected / 4, 1e-9);
  EXPECT_THROW(stopped_down.set_optics({-1, 2, 3.75, 0}), std::invalid_argument);
}

}  // namespace
}  // namespace papertrack::geometry
