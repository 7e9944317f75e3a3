// Tests of the world renderer (sim::MeshRenderer): a flat sheet against the exact planar renderer
// dot by dot (front and back), lens distortion against PinholeCamera::project, occlusion by
// capsules in front of and behind the sheet, capsule outlines where the camera model puts them,
// shading, the illumination gradient against image_effects, noise statistics, determinism, bad
// input, and a generous speed bound (the timed figures are bench/mesh_render_bench.cpp's).

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>
#include <vector>

#include "papertrack/geometry/camera.hpp"
#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/image_effects.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/planar_render.hpp"
#include "papertrack/sim/planar_view.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/sheet_shapes.hpp"

namespace papertrack::sim {
namespace {

using markers::Face;
using markers::SheetLayout;

const SheetLayout& a4() {
  static const SheetLayout layout = SheetLayout::make({});
  return layout;
}

// One renderer for the whole file: the textures are built once.
MeshRenderer& renderer() {
  static MeshRenderer r(a4());
  return r;
}

geometry::CameraIntrinsics intrinsics(const geometry::Distortion& distortion = {}) {
  geometry::CameraIntrinsics k;
  k.fx = k.fy = 1395.0;
  k.cx = 639.5;
  k.cy = 479.5;
  k.width_px = 1280;
  k.height_px = 960;
  k.distortion = distortion;
  return k;
}

geometry::PinholeCamera camera_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                                  const geometry::Distortion& distortion = {}) {
  return geometry::PinholeCamera("test", intrinsics(distortion),
                                 geometry::look_at(position, target, Eigen::Vector3d(0.3, 1, 0)));
}

// An A4 sheet flat at a placement, the scenarios' 4 mm grid.
WorldState flat_world(const SheetPlacement& placement) {
  WorldState world;
  world.sheet = flat_mesh(210, 297, 54, 76, placement);
  return world;
}

// A placement of the sheet centred at (x, y, z), turned by yaw, front or back up.
SheetPlacement placed(double x, double y, double z, double yaw, Face up) {
  return table_placement(210, 297, x, y, yaw, up, z);
}

// image_H_paper of a flat sheet seen by a camera without distortion (the planar renderer's input).
cv::Matx33d homography(const geometry::PinholeCamera& camera, const SheetPlacement& p) {
  const Eigen::Matrix3d R = camera.camera_T_world().linear();
  const Eigen::Vector3d t = camera.camera_T_world().translation();
  Eigen::Matrix3d M;
  M.col(0) = R * p.x_axis * 1e-3;
  M.col(1) = R * p.y_axis * 1e-3;
  M.col(2) = R * p.origin_m + t;
  const Eigen::Matrix3d H = camera.intrinsics().camera_matrix() * M;
  cv::Matx33d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      out(i, j) = H(i, j);
  return out;
}

FrameEffects no_light_effects() {
  FrameEffects e;
  e.ambient = 1.0;  // every surface at its own grey
  return e;
}

// Intensity-weighted centroid of the blob at `seed`: dark dots (front) or light dots (back). The
// 4-connected pixels beyond mid-grey locate it (within a window around the seed); they and their
// 8-neighbours are weighted by how far they are from the paper level towards the ink level,
// clamped to [0, 1].
std::optional<Point2> dot_centroid(const cv::Mat& f32, Point2 seed_px, double paper, double ink) {
  const double mid = 0.5 * (paper + ink);
  const auto in_dot = [&](float v) { return (v - mid) * (ink - paper) > 0; };
  const cv::Point seed(static_cast<int>(std::lround(seed_px.x)),
                       static_cast<int>(std::lround(seed_px.y)));
  constexpr int kHalf = 20;
  const cv::Rect window = cv::Rect(seed.x - kHalf, seed.y - kHalf, 2 * kHalf + 1, 2 * kHalf + 1) &
                          cv::Rect(0, 0, f32.cols, f32.rows);
  if (!window.contains(seed) || !in_dot(f32.at<float>(seed))) return std::nullopt;
  cv::Mat blob(window.size(), CV_8UC1, cv::Scalar(0));  // window coordinates
  const cv::Point origin = window.tl();
  std::vector<cv::Point> stack{seed};
  blob.at<std::uint8_t>(seed - origin) = 1;
  while (!stack.empty()) {
    const cv::Point p = stack.back();
    stack.pop_back();
    for (const cv::Point d :
         {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
      const cv::Point q = p + d;
      if (!window.contains(q)) return std::nullopt;  // not a dot
      if (blob.at<std::uint8_t>(q - origin) || !in_dot(f32.at<float>(q))) continue;
      blob.at<std::uint8_t>(q - origin) = 1;
      stack.push_back(q);
    }
  }
  cv::dilate(blob, blob, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  double sw = 0, sx = 0, sy = 0;
  for (int y = 0; y < blob.rows; ++y)
    for (int x = 0; x < blob.cols; ++x) {
      if (!blob.at<std::uint8_t>(y, x)) continue;
      const cv::Point p = origin + cv::Point(x, y);
      const double w = std::clamp((f32.at<float>(p) - paper) / (ink - paper), 0.0, 1.0);
      sw += w, sx += w * p.x, sy += w * p.y;
    }
  return Point2{sx / sw, sy / sw};
}

struct Offsets {
  int count = 0;
  double sum_x = 0, sum_y = 0, sum_sq = 0;
  void add(Point2 a, Point2 b) {
    ++count;
    sum_x += a.x - b.x;
    sum_y += a.y - b.y;
    sum_sq += (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y);
  }
  double mean_x() const { return sum_x / count; }
  double mean_y() const { return sum_y / count; }
  double rms() const { return std::sqrt(sum_sq / count); }
};

// ---------------------------------------------------------------------------------------------

// The mesh renderer against the exact-coverage planar renderer under the same views: dot
// centroids agree to a few thousandths of a pixel on average (the detector is measured on these
// frames to 0.25 px RMS), and the images to a fraction of a grey level.
void expect_agrees_with_planar_renderer(Face up) {
  Offsets mesh_vs_planar, mesh_vs_truth, planar_vs_truth;
  double mean_abs_difference = 0;
  const PlanarRenderOptions planar_options;
  const double paper =
      up == Face::kFront ? planar_options.paper_white_grey : planar_options.ink_grey;
  const double ink = up == Face::kFront ? planar_options.ink_grey : planar_options.paper_white_grey;
  constexpr int kViews = 5;
  for (int view = 0; view < kViews; ++view) {
    const SheetPlacement placement =
        placed(0.01 * view, -0.005 * view, 0.05e-3, 0.2 + 0.37 * view, up);
    const WorldState world = flat_world(placement);
    const Eigen::Vector3d target(0.01 * view, -0.005 * view, 0);
    const double tilt = (10 + 5 * view) * std::numbers::pi / 180, azimuth = 1.1 * view;
    const double distance = 0.65 + 0.07 * view;
    const geometry::PinholeCamera camera = camera_at(
        target + distance * Eigen::Vector3d(std::sin(tilt) * std::cos(azimuth),
                                            std::sin(tilt) * std::sin(azimuth), std::cos(tilt)),
        target);
    const cv::Mat mesh = renderer().render_f32(world, camera, no_light_effects(), 1);
    const cv::Matx33d H = homography(camera, placement);
    PlanarRenderOptions options;
    options.table_grey = world.table_grey;
    const cv::Mat planar = render_planar_f32(pattern_of(a4()), up, H, options);
    mean_abs_difference += cv::mean(cv::abs(mesh - planar))[0] / kViews;
    for (const auto& marker : a4().markers())
      for (const auto& dot : marker.dots) {
        const Point2 truth = project(H, dot.center_mm);
        const auto a = dot_centroid(mesh, truth, paper, ink);
        const auto b = dot_centroid(planar, truth, paper, ink);
        ASSERT_TRUE(a && b) << "dot of marker " << marker.id << " in view " << view;
        mesh_vs_planar.add(*a, *b);
        mesh_vs_truth.add(*a, truth);
        planar_vs_truth.add(*b, truth);
      }
  }
  std::printf(
      "%s face, %d dots: mesh - planar mean (%.4f, %.4f) px, rms %.4f px; mesh - truth "
      "mean (%.4f, %.4f) rms %.4f; planar - truth rms %.4f; mean |image difference| "
      "%.3f grey\n",
      up == Face::kFront ? "front" : "back", mesh_vs_planar.count, mesh_vs_planar.mean_x(),
      mesh_vs_planar.mean_y(), mesh_vs_planar.rms(), mesh_vs_truth.mean_x(), mesh_vs_truth.mean_y(),
      mesh_vs_truth.rms(), planar_vs_truth.rms(), mean_abs_difference);
  int dots = 0;
  for (const auto& marker : a4().markers())
    dots += static_cast<int>(marker.dots.size());
  EXPECT_EQ(mesh_vs_planar.count, kViews * dots);
  EXPECT_LT(std::abs(mesh_vs_planar.mean_x()), 0.01);
  EXPECT_LT(std::abs(mesh_vs_planar.mean_y()), 0.01);
  EXPECT_LT(mesh_vs_planar.rms(), 0.03);
  EXPECT_LT(std::abs(mesh_vs_truth.mean_x()), 0.01);
  EXPECT_LT(std::abs(mesh_vs_truth.mean_y()), 0.01);
  EXPECT_LT(mesh_vs_truth.rms(), 0.05);
  EXPECT_LT(mean_abs_difference, 0.5);
}

TEST(MeshRender, FlatSheetAgreesWithThePlanarRendererDotByDot) {
  expect_agrees_with_planar_renderer(Face::kFront);
}

TEST(MeshRender, BackFaceShowsInvertedColoursFromBehind) {
  // The same sheet turned over: the camera sees the back, whose print the planar renderer draws
  // colour-inverted at the same paper points.
  expect_agrees_with_planar_renderer(Face::kBack);
  // And directly: a point of a marker's A region is ink on the front and paper on the back.
  const auto& marker = a4().markers()[7];
  const Point2 a_point = marker.to_paper_mm({0.5, 8.5});  // A's left border, mid-height
  const geometry::PinholeCamera camera = camera_at({0.02, 0.01, 0.7}, {0, 0, 0});
  for (const Face up : {Face::kFront, Face::kBack}) {
    const SheetPlacement placement = placed(0, 0, 0.05e-3, 0.3, up);
    const cv::Mat image =
        renderer().render_f32(flat_world(placement), camera, no_light_effects(), 1);
    const auto pixel = camera.project(placement.point_m(a_point.x, a_point.y));
    ASSERT_TRUE(pixel);
    const float grey = image.at<float>(static_cast<int>(std::lround(pixel->y())),
                                       static_cast<int>(std::lround(pixel->x())));
    if (up == Face::kFront)
      EXPECT_LT(grey, 60) << "front: A is ink";
    else
      EXPECT_GT(grey, 190) << "back: A is paper-coloured";
  }
}

TEST(MeshRender, LensDistortionBendsStraightPaperLinesAsTheCameraModelSays) {
  // A strongly distorted lens and a sheet near the image corner, where barrel distortion bends
  // the sheet's straight edge by several pixels.
  const geometry::Distortion barrel{-0.3, 0.08, 0.0005, -0.0004, 0.0};
  const geometry::PinholeCamera camera = camera_at({0.0, 0.0, 0.65}, {0.0, 0.0, 0.0}, barrel);
  const SheetPlacement placement = placed(0.08, 0.03, 0.05e-3, 0.1, Face::kFront);
  const WorldState world = flat_world(placement);
  const cv::Mat image = renderer().render_f32(world, camera, no_light_effects(), 1);
  // The edge paper x = 210 mm, the one far from the image centre: where the image crosses
  // between table and paper grey along the edge's normal, against the projected paper points.
  const double level = 0.5 * (world.table_grey + 220.0);
  double worst = 0, bend = 0;
  const Eigen::Vector2d first = *camera.project(placement.point_m(210, 20));
  const Eigen::Vector2d last = *camera.project(placement.point_m(210, 277));
  for (double y_mm = 20; y_mm <= 277; y_mm += 12.85) {
    const Eigen::Vector2d p = *camera.project(placement.point_m(210, y_mm));
    const Eigen::Vector2d along = *camera.project(placement.point_m(210, y_mm + 1)) - p;
    const Eigen::Vector2d normal = Eigen::Vector2d(-along.y(), along.x()).normalized();
    ASSERT_TRUE(camera.is_in_image(p, 5));
    // Sample the image along the normal (bilinear), find the crossing of the mid level.
    const auto sample = [&](double s) {
      const Eigen::Vector2d q = p + s * normal;
      cv::Mat patch;
      cv::getRectSubPix(image, cv::Size(1, 1),
                        cv::Point2f(static_cast<float>(q.x()), static_cast<float>(q.y())), patch);
      return patch.at<float>(0, 0);
    };
    double crossing = 1e9;
    for (double s = -3; s < 3; s += 0.05) {
      const double a = sample(s) - level, b = sample(s + 0.05) - level;
      if ((a < 0) != (b < 0)) {
        crossing = s + 0.05 * a / (a - b);
        break;
      }
    }
    worst = std::max(worst, std::abs(crossing));
    // How far the projected edge strays from the chord between its ends.
    const Eigen::Vector2d chord = (last - first).normalized();
    bend = std::max(bend, std::abs((p - first).x() * chord.y() - (p - first).y() * chord.x()));
  }
  std::printf("distorted edge: %.1f px from its chord, rendered within %.3f px of the projection\n",
              bend, worst);
  EXPECT_GT(bend, 4.0) << "the test needs a visibly bent edge";
  EXPECT_LT(worst, 0.2);  // the crossing of a bilinearly sampled ramp: ~0.1 px itself

  // The dots under the same lens: their centroids where PinholeCamera::project puts them.
  Offsets offsets;
  for (const auto& marker : a4().markers())
    for (const auto& dot : marker.dots) {
      const auto truth = camera.project(placement.point_m(dot.center_mm.x, dot.center_mm.y));
      ASSERT_TRUE(truth);
      const auto c = dot_centroid(image, {truth->x(), truth->y()}, 220, 30);
      ASSERT_TRUE(c);
      offsets.add(*c, {truth->x(), truth->y()});
    }
  std::printf("distorted dots: mean (%.4f, %.4f) rms %.4f px\n", offsets.mean_x(), offsets.mean_y(),
              offsets.rms());
  EXPECT_LT(std::abs(offsets.mean_x()), 0.01);
  EXPECT_LT(std::abs(offsets.mean_y()), 0.01);
  EXPECT_LT(offsets.rms(), 0.05);
}

// A capsule of radius r around a horizontal segment at height z.
HandShape capsule_hand(Eigen::Vector3d a, Eigen::Vector3d b, double radius, double grey) {
  HandShape hand;
  hand.grey = grey;
  hand.parts.push_back({a, b, radius});
  return hand;
}

TEST(MeshRender, CapsulesHideWhatIsBehindThemAndNothingInFront) {
  const geometry::PinholeCamera camera = camera_at({0.03, 0.02, 0.8}, {0, 0, 0});
  // The sheet lifted flat 5 cm above the table.
  const SheetPlacement placement = placed(0, 0, 0.05, 0.2, Face::kFront);
  WorldState bare = flat_world(placement);
  WorldState with = bare;
  with.hands.push_back(
      capsule_hand({-0.03, 0.02, 0.10}, {0.03, 0.02, 0.10}, 0.012, 160));  // over it
  with.hands.push_back(
      capsule_hand({-0.03, -0.06, 0.02}, {0.03, -0.06, 0.02}, 0.012, 160));  // under it
  with.hands.push_back(
      capsule_hand({0.17, 0.0, 0.02}, {0.17, 0.06, 0.02}, 0.012, 160));  // beside it
  with.hands.push_back(
      capsule_hand({0.17, -0.08, 0.03}, {0.17, -0.08, 0.03}, 0.01, 200));  // a ball beside it
  const cv::Mat plain = renderer().render_f32(bare, camera, no_light_effects(), 1);
  const cv::Mat hidden = renderer().render_f32(with, camera, no_light_effects(), 1);
  EXPECT_EQ(renderer().last_stats().capsules_drawn, 4);
  const auto pixel = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d q = *camera.project(p);
    return cv::Point(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
  };
  // Over the sheet: the capsule's grey (ambient 1: no shading) where its middle is.
  EXPECT_NEAR(hidden.at<float>(pixel({0, 0.02, 0.112})), 160, 1.0);
  // Beside the sheet: over the table.
  EXPECT_NEAR(hidden.at<float>(pixel({0.17, 0.03, 0.032})), 160, 1.0);
  EXPECT_NEAR(plain.at<float>(pixel({0.17, 0.03, 0.032})), bare.table_grey, 1.0);
  // A capsule with both ends at one point is a ball.
  EXPECT_NEAR(hidden.at<float>(pixel({0.17, -0.08, 0.04})), 200, 1.0);
  EXPECT_NEAR(hidden.at<float>(pixel({0.17, -0.08 + 0.013, 0.03})), bare.table_grey, 1.0);
  // Under the sheet: nothing changes anywhere its projection falls on the sheet.
  const cv::Point lo = pixel({-0.045, -0.075, 0.0}), hi = pixel({0.045, -0.045, 0.0});
  const cv::Rect under = cv::Rect(lo, hi) | cv::Rect(hi, lo);
  double changed = 0;
  for (int y = under.y; y < under.y + under.height; ++y)
    for (int x = under.x; x < under.x + under.width; ++x)
      changed = std::max(changed, double(std::abs(hidden.at<float>(y, x) - plain.at<float>(y, x))));
  EXPECT_EQ(changed, 0.0) << "a capsule under the sheet shows through";
  // The sheet around the capsule over it is untouched too, beyond its outline.
  EXPECT_EQ(hidden.at<float>(pixel({0, 0.06, 0.05})), plain.at<float>(pixel({0, 0.06, 0.05})));
}

TEST(MeshRender, CapsuleOutlineLiesWhereTheCameraModelPutsIt) {
  // A long capsule across the image, seen from straight above through a distorted lens: the
  // rendered outline crosses mid-grey where the silhouette (the ray tangent to the cylinder)
  // projects.
  const geometry::Distortion lens{-0.08, 0.03, 0.0002, 0.0001, 0.0};
  const geometry::PinholeCamera camera = camera_at({0.0, 0.0, 0.8}, {0.0, 0.0, 0.0}, lens);
  WorldState world = flat_world(placed(5, 5, 0.05e-3, 0, Face::kFront));  // sheet out of view
  const double radius = 0.015, z = 0.1;
  world.hands.push_back(capsule_hand({-0.25, 0.05, z}, {0.25, 0.05, z}, radius, 200));
  const cv::Mat image = renderer().render_f32(world, camera, no_light_effects(), 1);
  const Eigen::Vector3d c = camera.position_world();
  double worst = 0;
  for (double x = -0.15; x <= 0.15; x += 0.03) {
    // The tangent point on the far side from the camera of the circle of radius r around the
    // axis point (x, 0.05, z), in the plane x = const: the silhouette for a ray in that plane.
    const Eigen::Vector2d to_axis(0.05 - c.y(), z - c.z());  // (y, z) from the camera
    const double d = to_axis.norm(), half_angle = std::asin(radius / d);
    const double base = std::atan2(to_axis.y(), to_axis.x());
    for (const double side : {-1.0, 1.0}) {
      const double angle = base + side * half_angle;
      const double along = std::sqrt(d * d - radius * radius);
      const Eigen::Vector3d tangent(x, c.y() + along * std::cos(angle),
                                    c.z() + along * std::sin(angle));
      const Eigen::Vector2d p = *camera.project(tangent);
      // Scan across the outline (image y near the capsule's axis), find the mid-level crossing.
      const double level = 0.5 * (world.table_grey + 200.0);
      const int column = static_cast<int>(std::lround(p.x()));
      double crossing = 1e9;
      for (int row = static_cast<int>(p.y()) - 3; row < static_cast<int>(p.y()) + 3; ++row) {
        const double a = image.at<float>(row, column) - level,
                     b = image.at<float>(row + 1, column) - level;
        if ((a < 0) != (b < 0)) crossing = row + a / (a - b);
      }
      // The outline is nearly horizontal: compare rows at the scanned column.
      const Eigen::Vector2d q = *camera.project(tangent + Eigen::Vector3d(1e-4, 0, 0));
      const double slope = (q.y() - p.y()) / (q.x() - p.x());
      const double expected = p.y() + slope * (column - p.x());
      worst = std::max(worst, std::abs(crossing - expected));
    }
  }
  std::printf("capsule outline within %.3f px of its projection\n", worst);
  EXPECT_LT(worst, 0.2);  // the crossing of a bilinearly sampled ramp: ~0.1 px itself
}

TEST(MeshRender, ShadingFollowsTheLight) {
  const geometry::PinholeCamera camera = camera_at({0.0, 0.0, 0.8}, {0, 0, 0});
  FrameEffects effects;
  effects.light_direction_world = {0, 0, 1};
  effects.ambient = 0.3;
  // Flat and facing up: exactly its grey (the light's reference).
  const WorldState flat = flat_world(placed(0, 0, 0.05e-3, 0, Face::kFront));
  const cv::Mat up = renderer().render_f32(flat, camera, effects, 1);
  const Eigen::Vector2d centre = *camera.project(flat.sheet.point_m(105, 2.0));  // top margin
  EXPECT_NEAR(up.at<float>(static_cast<int>(centre.y()), static_cast<int>(centre.x())), 220, 0.5);
  // Tilted by 50 degrees about its x axis: Lambert's cosine on the diffuse share.
  const double tilt = 50 * std::numbers::pi / 180;
  SheetPlacement tilted = placed(0, 0, 0.2, 0, Face::kFront);
  tilted.y_axis = Eigen::Vector3d(0, -std::cos(tilt), std::sin(tilt));
  tilted.origin_m = Eigen::Vector3d(-0.105, 0.0, 0.12);
  const WorldState leaning = flat_world(tilted);
  const cv::Mat image = renderer().render_f32(leaning, camera, effects, 1);
  const Eigen::Vector2d p = *camera.project(leaning.sheet.point_m(105, 2.5));
  const double expected = 220 * (0.3 + 0.7 * std::cos(tilt));
  EXPECT_NEAR(
      image.at<float>(static_cast<int>(std::lround(p.y())), static_cast<int>(std::lround(p.x()))),
      expected, 1.0);
}

TEST(MeshRender, IlluminationGradientIsImageEffectsOwn) {
  const geometry::PinholeCamera camera = camera_at({0.0, 0.0, 0.8}, {0, 0, 0});
  const WorldState table_only = flat_world(placed(5, 5, 0.05e-3, 0, Face::kFront));
  FrameEffects effects;
  effects.illumination = {2.0, 35.0};
  const cv::Mat image = renderer().render_f32(table_only, camera, effects, 1);
  cv::Mat reference(image.size(), CV_32FC1, cv::Scalar(table_only.table_grey));
  apply_illumination(reference, effects.illumination);
  double worst = 0;
  cv::minMaxLoc(cv::abs(image - reference), nullptr, &worst);
  EXPECT_LT(worst, 1e-3);
}

TEST(MeshRender, NoiseHasTheRequestedSpreadAndDependsOnTheSeedOnly) {
  const geometry::PinholeCamera camera = camera_at({0.0, 0.0, 0.8}, {0, 0, 0});
  const WorldState table_only = flat_world(placed(5, 5, 0.05e-3, 0, Face::kFront));
  FrameEffects effects;
  effects.noise_sigma_grey = 3.0;
  const cv::Mat a = renderer().render_f32(table_only, camera, effects, 11);
  const cv::Mat b = renderer().render_f32(table_only, camera, effects, 12);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a, mean, stddev);
  EXPECT_NEAR(mean[0], table_only.table_grey, 0.02);
  EXPECT_NEAR(stddev[0], 3.0, 0.03);
  // Two seeds: uncorrelated fields; neighbouring pixels too.
  const cv::Mat da = a - mean[0], db = b - mean[0];
  const double n = static_cast<double>(a.total());
  EXPECT_LT(std::abs(da.dot(db) / n / 9.0), 0.01);
  EXPECT_LT(std::abs(da(cv::Rect(0, 0, 1279, 960)).dot(da(cv::Rect(1, 0, 1279, 960))) / n / 9.0),
            0.01);
  // Photon noise: the variance grows by the gain times the grey level.
  effects.shot_noise_gain = 0.2;
  cv::meanStdDev(renderer().render_f32(table_only, camera, effects, 13), mean, stddev);
  EXPECT_NEAR(stddev[0] * stddev[0], 9.0 + 0.2 * table_only.table_grey, 0.5);
}

TEST(MeshRender, FramesAreDeterministicForASeed) {
  const auto rig = geometry::make_default_rig();
  ScenarioOptions options;
  options.with_hands = true;
  const WorldState world = make_scenario("cylinder", 3, options)->at(0);
  FrameEffects effects;
  effects.blur_sigma_px = 0.7;
  effects.noise_sigma_grey = 2.0;
  effects.illumination = {1.5, 20};
  const cv::Mat first = renderer().render(world, rig[2], effects, 5);
  ASSERT_EQ(first.type(), CV_8UC1);
  ASSERT_EQ(first.size(), cv::Size(1280, 960));
  // Another camera in between changes nothing; nor does a fresh renderer or a copy.
  renderer().render(world, rig[0], effects, 5);
  EXPECT_EQ(cv::norm(first, renderer().render(world, rig[2], effects, 5), cv::NORM_INF), 0);
  MeshRenderer fresh(a4());
  EXPECT_EQ(cv::norm(first, fresh.render(world, rig[2], effects, 5), cv::NORM_INF), 0);
  MeshRenderer copy = fresh;
  EXPECT_EQ(cv::norm(first, copy.render(world, rig[2], effects, 5), cv::NORM_INF), 0);
  // Another seed: other noise, the same picture.
  const cv::Mat other = renderer().render(world, rig[2], effects, 6);
  EXPECT_GT(cv::norm(first, other, cv::NORM_L1) / static_cast<double>(first.total()), 1.0);
  EXPECT_NEAR(cv::mean(first)[0], cv::mean(other)[0], 0.02);
  // The 8-bit frame is the float frame rounded and saturated.
  const cv::Mat f32 = renderer().render_f32(world, rig[2], effects, 5);
  cv::Mat rounded;
  f32.convertTo(rounded, CV_8U);
  EXPECT_LE(cv::norm(first, rounded, cv::NORM_INF), 1);  // ties may round either way
}

TEST(MeshRender, MotionBlurAveragesTheFrameAlongTheMotion) {
  const geometry::PinholeCamera camera = camera_at({0.0, 0.0, 0.8}, {0, 0, 0});
  const WorldState world = flat_world(placed(0, 0, 0.05e-3, 0.4, Face::kFront));
  FrameEffects effects = no_light_effects();
  const cv::Mat sharp = renderer().render_f32(world, camera, effects, 1);
  const Eigen::Vector2d motion(9.0, -4.0);
  effects.motion_blur_px = motion;
  const cv::Mat smeared = renderer().render_f32(world, camera, effects, 1);
  // The reference: the sharp frame shifted along the motion and averaged.
  cv::Mat reference(sharp.size(), CV_32FC1, cv::Scalar(0));
  constexpr int kSteps = 64;
  for (int q = 0; q < kSteps; ++q) {
    const double k = (q + 0.5) / kSteps - 0.5;
    const cv::Matx23d shift(1, 0, k * motion.x(), 0, 1, k * motion.y());
    cv::Mat moved;
    cv::warpAffine(sharp, moved, shift, sharp.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    reference += moved / kSteps;
  }
  const cv::Rect inner(20, 20, sharp.cols - 40, sharp.rows - 40);
  const double contrast = 220 - 30;
  double worst = 0;
  cv::minMaxLoc(cv::abs(smeared(inner) - reference(inner)), nullptr, &worst);
  std::printf("motion blur: worst difference from the shifted mean %.2f grey\n", worst);
  EXPECT_LT(worst, 0.03 * contrast);  // the kernel's splat adds a sub-pixel tent
  EXPECT_GT(cv::norm(sharp(inner), smeared(inner), cv::NORM_INF), 0.3 * contrast);
  EXPECT_NEAR(cv::mean(smeared)[0], cv::mean(sharp)[0], 0.01);
}

TEST(MeshRender, BadInputIsRefusedWithAReason) {
  const geometry::PinholeCamera camera = camera_at({0.0, 0.0, 0.8}, {0, 0, 0});
  const WorldState good = flat_world(placed(0, 0, 0.05e-3, 0, Face::kFront));
  WorldState letter = good;
  letter.sheet.width_mm = 215.9;
  EXPECT_THROW(renderer().render(letter, camera, {}, 1), std::invalid_argument);
  WorldState broken = good;
  broken.sheet.nodes_m.pop_back();
  EXPECT_THROW(renderer().render(broken, camera, {}, 1), std::invalid_argument);
  WorldState nan_node = good;
  nan_node.sheet.nodes_m[10].x() = std::nan("");
  EXPECT_THROW(renderer().render(nan_node, camera, {}, 1), std::invalid_argument);
  WorldState flat_capsule = good;
  flat_capsule.hands.push_back(capsule_hand({0, 0, 0.1}, {0.1, 0, 0.1}, 0.0, 150));
  EXPECT_THROW(renderer().render(flat_capsule, camera, {}, 1), std::invalid_argument);
  FrameEffects dark;
  dark.ambient = 0;
  EXPECT_THROW(renderer().render(good, camera, dark, 1), std::invalid_argument);
  FrameEffects negative_noise;
  negative_noise.noise_sigma_grey = -1;
  EXPECT_THROW(renderer().render(good, camera, negative_noise, 1), std::invalid_argument);
  FrameEffects brighter_far;
  brighter_far.illumination.ratio = 0.5;
  EXPECT_THROW(renderer().render(good, camera, brighter_far, 1), std::invalid_argument);
  RenderOptions no_dpi;
  no_dpi.texture_dpi = 0;
  EXPECT_THROW(MeshRenderer(a4(), no_dpi), std::invalid_argument);
  RenderOptions huge;
  huge.texture_dpi = 2400;  // A4 at 2400 dpi is 39 million texels
  EXPECT_THROW(MeshRenderer(a4(), huge), std::invalid_argument);
  RenderOptions no_samples;
  no_samples.edge_samples_per_axis = 0;
  EXPECT_THROW(MeshRenderer(a4(), no_samples), std::invalid_argument);
}

TEST(MeshRender, ADefaultRigFrameWithHandsIsQuick) {
  // Not a benchmark: a bound loose enough for sanitizer builds, tight enough to catch a
  // renderer that went quadratic. The figures are bench/mesh_render_bench's.
  const auto rig = geometry::make_default_rig();
  ScenarioOptions options;
  options.with_hands = true;
  const WorldState world = make_scenario("pickup", 2, options)->at(3.0);
  FrameEffects effects;
  effects.blur_sigma_px = 0.7;
  effects.noise_sigma_grey = 2.0;
  renderer().render(world, rig[1], effects, 1);  // the camera's ray table
  const auto start = std::chrono::steady_clock::now();
  for (std::uint32_t seed = 0; seed < 3; ++seed)
    renderer().render(world, rig[1], effects, seed);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / 3;
  std::printf(
      "pickup with a hand, camera 1: %.1f ms per frame (%d triangles, %d capsules, %d "
      "edge pixels)\n",
      1e3 * seconds, renderer().last_stats().triangles_drawn,
      renderer().last_stats().capsules_drawn, renderer().last_stats().edge_pixels);
  EXPECT_GT(renderer().last_stats().capsules_drawn, 0);
  EXPECT_LT(seconds, 1.0);
}

}  // namespace
}  // namespace papertrack::sim
