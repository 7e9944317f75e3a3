// Tests of the planar renderer (common/sim): views and ground truth, exact coverage, rendered dot
// centroids against their projections, the back face, and the image effects.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/coverage_raster.hpp"
#include "papertrack/sim/image_effects.hpp"
#include "papertrack/sim/planar_render.hpp"
#include "papertrack/sim/planar_view.hpp"

namespace papertrack::sim {
namespace {

using markers::SheetLayout;

const SheetLayout& a4_layout() {
  static const SheetLayout layout = SheetLayout::make({});
  return layout;
}

double distance(Point2 a, Point2 b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

// Intensity-weighted centroid of the dark blob at `seed_px`: the 4-connected pixels below
// mid-grey locate the blob; the centroid weights them and their 8-neighbours (which hold the rest
// of the edge pixels) by how dark they are, (paper - I) / (paper - ink) clamped to [0, 1].
Point2 dark_centroid(const cv::Mat& f32, Point2 seed_px, double paper, double ink) {
  const double mid = 0.5 * (paper + ink);
  const cv::Point seed(int(std::lround(seed_px.x)), int(std::lround(seed_px.y)));
  if (f32.at<float>(seed) >= mid) return {-1e9, -1e9};
  cv::Mat blob(f32.size(), CV_8UC1, cv::Scalar(0));
  std::vector<cv::Point> stack{seed};
  blob.at<std::uint8_t>(seed) = 1;
  int count = 0;
  cv::Rect box(seed, cv::Size(1, 1));
  while (!stack.empty() && ++count < 10000) {
    const cv::Point p = stack.back();
    stack.pop_back();
    box |= cv::Rect(p, cv::Size(1, 1));
    for (const cv::Point d :
         {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
      const cv::Point q = p + d;
      if (q.x < 0 || q.y < 0 || q.x >= f32.cols || q.y >= f32.rows || blob.at<std::uint8_t>(q))
        continue;
      if (f32.at<float>(q) < mid) blob.at<std::uint8_t>(q) = 1, stack.push_back(q);
    }
  }
  const cv::Rect grown =
      (box + cv::Point(-1, -1) + cv::Size(2, 2)) & cv::Rect(0, 0, f32.cols, f32.rows);
  cv::Mat roi = blob(grown);
  cv::dilate(roi, roi, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  double sw = 0, sx = 0, sy = 0;
  for (int y = std::max(0, box.y - 1); y <= std::min(f32.rows - 1, box.br().y); ++y)
    for (int x = std::max(0, box.x - 1); x <= std::min(f32.cols - 1, box.br().x); ++x) {
      if (!blob.at<std::uint8_t>(y, x)) continue;
      const double w = std::clamp((paper - f32.at<float>(y, x)) / (paper - ink), 0.0, 1.0);
      sw += w, sx += w * x, sy += w * y;
    }
  return {sx / sw, sy / sw};
}

// ---------------------------------------------------------------------------------------------
// Views and ground truth

TEST(PlanarView, FrontoParallelViewIsAScaledTranslation) {
  const PinholeCamera camera;
  SheetView view;
  view.distance_mm = 550;
  const auto H = homography_for_view(camera, view, a4_layout().spec());
  const Point2 centre = project(H, {105, 148.5});
  EXPECT_NEAR(centre.x, camera.principal_point_px.x, 1e-9);
  EXPECT_NEAR(centre.y, camera.principal_point_px.y, 1e-9);
  const Point2 right = project(H, {115, 148.5}), below = project(H, {105, 158.5});
  const double scale = camera.focal_px * 10 / 550;
  EXPECT_NEAR(right.x - centre.x, scale, 1e-9);
  EXPECT_NEAR(right.y - centre.y, 0, 1e-9);
  EXPECT_NEAR(below.y - centre.y, scale, 1e-9);
  EXPECT_NEAR(depth(H, {0, 0}), 550, 1e-9);

  // Off the optical axis: the pivot lands on the requested pixel at the requested depth.
  view.pivot_mm = Point2{20, 30};
  view.pivot_image_px = Point2{100.25, 850.5};
  view.tilt_deg = 35;
  const auto off = homography_for_view(camera, view, a4_layout().spec());
  EXPECT_NEAR(project(off, {20, 30}).x, 100.25, 1e-9);
  EXPECT_NEAR(project(off, {20, 30}).y, 850.5, 1e-9);
  EXPECT_NEAR(depth(off, {20, 30}), 550, 1e-9);
}

TEST(PlanarView, RotationTiltAndBackFaceMoveThePaperAsDocumented) {
  const PinholeCamera camera;
  const auto& spec = a4_layout().spec();
  SheetView view;
  view.in_plane_deg = 90;  // paper x turns towards image y
  auto H = homography_for_view(camera, view, spec);
  Point2 c = project(H, {105, 148.5}), r = project(H, {115, 148.5});
  EXPECT_NEAR(r.x - c.x, 0, 1e-9);
  EXPECT_GT(r.y - c.y, 10);

  view = {};
  view.tilt_deg = 30;  // about image x: the upper half comes nearer
  H = homography_for_view(camera, view, spec);
  EXPECT_LT(depth(H, {105, 0}), view.distance_mm);
  EXPECT_GT(depth(H, {105, 297}), view.distance_mm);
  EXPECT_NEAR(depth(H, {105, 0}), view.distance_mm - 148.5 * std::sin(std::numbers::pi / 6), 1e-9);
  // Nearer means larger: the top edge is wider than the bottom edge.
  const double top = distance(project(H, {0, 0}), project(H, {210, 0}));
  const double bottom = distance(project(H, {0, 297}), project(H, {210, 297}));
  EXPECT_GT(top, bottom * 1.2);

  view = {};
  view.face = Face::kBack;  // seen from behind: mirrored left-right, paper z towards the camera
  H = homography_for_view(camera, view, spec);
  c = project(H, {105, 148.5}), r = project(H, {115, 148.5});
  EXPECT_LT(r.x - c.x, -10);
  EXPECT_GT(project(H, {105, 158.5}).y - c.y, 10);
  EXPECT_LT(cv::determinant(camera.intrinsics().inv() * H), 0);
}

TEST(PlanarView, MinMarkerHeightIsReachedAndSheetFits) {
  PinholeCamera camera;
  camera.focal_px = 2400;  // a steep 60 degree tilt needs a long lens for 80 px markers
  const auto& layout = a4_layout();
  SheetView view;
  view.in_plane_deg = 37;
  view.tilt_deg = 60;
  view.tilt_axis_deg = 20;
  view = with_min_marker_height(camera, view, layout, 80);
  const auto H = homography_for_view(camera, view, layout.spec());
  EXPECT_NEAR(min_marker_height_px(H, layout), 80, 1e-6);
  // Under a 60 degree tilt the nearest markers are much taller than the furthest.
  double tallest = 0;
  for (const auto& m : layout.markers())
    tallest = std::max(tallest, marker_height_px(H, m));
  EXPECT_GT(tallest, 1.5 * 80);
  EXPECT_THROW(with_min_marker_height(camera, view, layout, -1), std::invalid_argument);
  // With a wide lens no distance shows every marker 80 px tall at this tilt.
  EXPECT_THROW(with_min_marker_height(PinholeCamera{}, view, layout, 80), std::invalid_argument);
  camera.focal_px = 1100;

  SheetView close;
  close.distance_mm = 200;  // the sheet overflows the frame
  EXPECT_FALSE(paper_in_image(homography_for_view(camera, close, layout.spec()), layout.spec(),
                              camera.image_size));
  SheetView far;
  far.distance_mm = 1500;
  EXPECT_TRUE(paper_in_image(homography_for_view(camera, far, layout.spec()), layout.spec(),
                             camera.image_size, 20));
}

TEST(PlanarView, GroundTruthProjectsTheLayoutsPaperPoints) {
  const PinholeCamera camera;
  const auto& layout = a4_layout();
  SheetView view;
  view.in_plane_deg = -25;
  view.tilt_deg = 40;
  view.tilt_axis_deg = 70;
  view.pivot_mm = Point2{30, 40};  // top-left corner region on the optical axis: part leaves
  view.distance_mm = 400;
  const auto H = homography_for_view(camera, view, layout.spec());
  const auto truth = ground_truth(layout, H, camera.image_size);
  ASSERT_EQ(truth.size(), layout.markers().size());
  int in_image = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const auto& m = layout.markers()[k];
    const auto& t = truth[k];
    EXPECT_EQ(t.id, m.id);
    ASSERT_EQ(t.dots.size(), m.dots.size());
    // Independent projection: camera point = K (R (p - pivot) + (0, 0, d)).
    for (std::size_t j = 0; j < m.dots.size(); ++j) {
      const Point2 p = m.dots[j].center_mm;
      const cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1);
      EXPECT_EQ(t.dots[j].bar, m.dots[j].bar);
      EXPECT_EQ(t.dots[j].index, m.dots[j].index);
      EXPECT_NEAR(t.dots[j].center_px.x, q[0] / q[2], 1e-9);
      EXPECT_NEAR(t.dots[j].center_px.y, q[1] / q[2], 1e-9);
    }
    in_image += t.in_image;
    EXPECT_NEAR(t.height_px, marker_height_px(H, m), 1e-12);
  }
  // The pivot's marker sits at the image centre; markers far from it are cut off.
  EXPECT_TRUE(truth[0].in_image);
  EXPECT_GT(in_image, 3);
  EXPECT_LT(in_image, 30);
}

// ---------------------------------------------------------------------------------------------
// Exact coverage

double overlap(double a0, double a1, double b0, double b1) {
  return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
}

TEST(CoverageRaster, AxisAlignedRectangleCoversExactAreas) {
  CoverageRaster raster({20, 15});
  const double x0 = 3.27, y0 = 2.61, x1 = 11.9, y1 = 9.05;                    // pixel coordinates
  const std::vector<Point2> rect = {{x0, y0}, {x0, y1}, {x1, y1}, {x1, y0}};  // either orientation
  raster.add_polygon(rect, 2.0);
  cv::Mat cov;
  raster.resolve(cov, 1.0f);
  for (int y = 0; y < 15; ++y)
    for (int x = 0; x < 20; ++x) {
      const double expected =
          1.0 + 2.0 * overlap(x - 0.5, x + 0.5, x0, x1) * overlap(y - 0.5, y + 0.5, y0, y1);
      ASSERT_NEAR(cov.at<float>(y, x), expected, 1e-5) << x << "," << y;
    }
  // Integrating in place gives the same image and empties the raster.
  const cv::Mat taken = raster.take_resolved(1.0f);
  EXPECT_EQ(cv::norm(taken, cov, cv::NORM_INF), 0.0);
  const cv::Mat empty = raster.take_resolved(3.0f);
  EXPECT_EQ(cv::norm(empty, cv::Mat(15, 20, CV_32FC1, cv::Scalar(3.0)), cv::NORM_INF), 0.0);
}

TEST(CoverageRaster, RotatedAndClippedPolygonsKeepTheirArea) {
  CoverageRaster raster({64, 48});
  // A rotated square of side 10 inside the image, and a triangle half outside the left edge.
  const double a = 0.4;
  std::vector<Point2> square;
  for (int k = 0; k < 4; ++k) {
    const double t = a + k * std::numbers::pi / 2;
    square.push_back(
        {30.2 + 5 * std::sqrt(2.0) * std::cos(t), 20.7 + 5 * std::sqrt(2.0) * std::sin(t)});
  }
  raster.add_polygon(square, 1.0);
  cv::Mat cov;
  raster.resolve(cov, 0.0f);
  EXPECT_NEAR(cv::sum(cov)[0], 100.0, 1e-3);
  EXPECT_LE(*std::max_element(cov.begin<float>(), cov.end<float>()), 1.0f + 1e-5f);

  raster.clear();
  // Rectangle x in [-10.5, 9.5] (10 px of it inside, from the image edge at -0.5), y in
  // [9.5, 19.5].
  raster.add_polygon(std::vector<Point2>{{-10.5, 9.5}, {9.5, 9.5}, {9.5, 19.5}, {-10.5, 19.5}},
                     1.0);
  raster.resolve(cov, 0.0f);
  EXPECT_NEAR(cv::sum(cov)[0], 100.0, 1e-3);
  EXPECT_NEAR(cov.at<float>(12, 0), 1.0, 1e-6);
  // Nested shapes: weights add linearly (a hole of weight -1 inside the rectangle).
  raster.add_polygon(std::vector<Point2>{{2.5, 12.5}, {6.5, 12.5}, {6.5, 16.5}, {2.5, 16.5}}, -1.0);
  raster.resolve(cov, 0.0f);
  EXPECT_NEAR(cv::sum(cov)[0], 84.0, 1e-3);
  EXPECT_NEAR(cov.at<float>(14, 4), 0.0, 1e-6);
}

// ---------------------------------------------------------------------------------------------
// Rendering

TEST(PlanarRender, FrontoParallelDotCentroidsMatchTheirProjections) {
  // High resolution: one marker unit = 20 px, so dots are 20 px squares. Off-grid pivot so that
  // dot edges fall at arbitrary sub-pixel positions.
  const PinholeCamera camera;
  const auto& layout = a4_layout();
  const auto& marker = layout.markers()[7];
  SheetView view;
  view.pivot_mm = Point2{marker.center_mm.x + 0.123, marker.center_mm.y - 0.377};
  view.distance_mm = camera.focal_px * layout.unit_mm() / 20.0;
  const auto H = homography_for_view(camera, view, layout.spec());
  PlanarRenderOptions options;
  const cv::Mat f32 = render_planar_f32(pattern_of(layout), Face::kFront, H, options);
  cv::Mat grey8 = render_planar(layout, Face::kFront, H, options);
  cv::Mat from8;
  grey8.convertTo(from8, CV_32F);
  const auto truth = ground_truth(layout, H, camera.image_size);
  const auto& t = truth[7];
  ASSERT_TRUE(t.in_image);
  ASSERT_GE(t.dots.size(), 4u);
  for (const auto& d : t.dots) {
    for (const cv::Mat* image : std::initializer_list<const cv::Mat*>{&f32, &from8}) {
      const Point2 c =
          dark_centroid(*image, d.center_px, options.paper_white_grey, options.ink_grey);
      EXPECT_NEAR(c.x, d.center_px.x, 0.05);
      EXPECT_NEAR(c.y, d.center_px.y, 0.05);
      // Area sampling leaves at most 1 / (8 x dot size) per axis (edge pixels' own centroids).
      EXPECT_LT(distance(c, d.center_px), std::sqrt(2.0) / (8 * 20.0) + 2e-3);
    }
  }
  // Inside the marker's root region (left border, 0.5 units in) the ink level, on the paper
  // between markers the white level, off the paper the table.
  const Point2 in_a = project(H, marker.to_paper_mm({0.5, 8.5}));
  EXPECT_NEAR(f32.at<float>(int(std::lround(in_a.y)), int(std::lround(in_a.x))), options.ink_grey,
              1e-3);
  const Point2 gap = project(H, marker.to_paper_mm({-0.7, 8.5}));
  EXPECT_NEAR(f32.at<float>(int(std::lround(gap.y)), int(std::lround(gap.x))),
              options.paper_white_grey, 1e-3);
}

TEST(PlanarRender, PerspectiveDotCentroidsAreUnbiased) {
  const PinholeCamera camera;
  const auto& layout = a4_layout();
  SheetView view;
  view.in_plane_deg = 37;
  view.tilt_deg = 40;
  view.tilt_axis_deg = 10;
  view = with_min_marker_height(camera, view, layout, 62);
  const auto H = homography_for_view(camera, view, layout.spec());
  ASSERT_TRUE(paper_in_image(H, layout.spec(), camera.image_size));
  PlanarRenderOptions options;
  const cv::Mat f32 = render_planar_f32(pattern_of(layout), Face::kFront, H, options);
  double sum_dx = 0, sum_dy = 0, worst = 0;
  int n = 0;
  for (const auto& t : ground_truth(layout, H, camera.image_size))
    for (const auto& d : t.dots) {
      const Point2 c = dark_centroid(f32, d.center_px, options.paper_white_grey, options.ink_grey);
      sum_dx += c.x - d.center_px.x, sum_dy += c.y - d.center_px.y;
      worst = std::max(worst, distance(c, d.center_px));
      ++n;
    }
  ASSERT_GT(n, 300);
  std::printf("perspective dots: %d, mean error (%.4f, %.4f) px, worst %.4f px\n", n, sum_dx / n,
              sum_dy / n, worst);
  EXPECT_LT(std::abs(sum_dx / n), 0.01);
  EXPECT_LT(std::abs(sum_dy / n), 0.01);
  // Dots here are about 3.6 px wide: area sampling alone allows sqrt(2) / (8 x 3.6) = 0.05 px.
  EXPECT_LT(worst, 0.06);
}

TEST(PlanarRender, BackFaceIsTheInvertedPrintAtTheSamePaperPoints) {
  const PinholeCamera camera;
  const auto& layout = a4_layout();
  SheetView view;
  view.tilt_deg = 25;
  view.in_plane_deg = 10;
  view.distance_mm = 700;
  const auto H = homography_for_view(camera, view, layout.spec());
  PlanarRenderOptions options;
  const auto pattern = pattern_of(layout);
  const cv::Mat front = render_planar_f32(pattern, Face::kFront, H, options);
  const cv::Mat back = render_planar_f32(pattern, Face::kBack, H, options);
  // On the paper, front + back = white + ink; off it both show the table.
  int on_paper = 0;
  for (int y = 0; y < front.rows; y += 7)
    for (int x = 0; x < front.cols; x += 7) {
      const float f = front.at<float>(y, x), b = back.at<float>(y, x);
      const cv::Vec3d q = H.inv() * cv::Vec3d(x, y, 1);
      const Point2 p{q[0] / q[2], q[1] / q[2]};
      const bool inside = p.x > 1 && p.y > 1 && p.x < 209 && p.y < 296;
      const bool outside = p.x < -1 || p.y < -1 || p.x > 211 || p.y > 298;
      if (inside) {
        ++on_paper;
        ASSERT_NEAR(f + b, options.paper_white_grey + options.ink_grey, 1e-2) << x << "," << y;
      } else if (outside) {
        ASSERT_NEAR(f, options.table_grey, 1e-3);
        ASSERT_NEAR(b, options.table_grey, 1e-3);
      }
    }
  EXPECT_GT(on_paper, 2000);
}

TEST(PlanarRender, BackViewShowsWhiteDotsMirrored) {
  const PinholeCamera camera;
  const auto& layout = a4_layout();
  SheetView view;
  view.face = Face::kBack;
  view.distance_mm = 700;
  const auto H = homography_for_view(camera, view, layout.spec());
  PlanarRenderOptions options;
  const cv::Mat back = render_planar_f32(pattern_of(layout), Face::kBack, H, options);
  const auto truth = ground_truth(layout, H, camera.image_size);
  int checked = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const auto& m = layout.markers()[k];
    for (std::size_t j = 0; j < truth[k].dots.size(); ++j) {
      const auto& d = truth[k].dots[j];
      const Point2 c = d.center_px;
      EXPECT_NEAR(back.at<float>(int(std::lround(c.y)), int(std::lround(c.x))),
                  options.paper_white_grey, 1e-3);
      // Seen from behind, dot index grows to the left in the image.
      if (d.index > 0) {
        EXPECT_LT(c.x, truth[k].dots[j - 1].center_px.x);
        ++checked;
      }
    }
    // The bar between dots is black on the back; A's border is white.
    const Point2 bar = project(H, m.to_paper_mm({1.5, 2.5}));
    EXPECT_NEAR(back.at<float>(int(std::lround(bar.y)), int(std::lround(bar.x))), options.ink_grey,
                1e-3);
    const Point2 border = project(H, m.to_paper_mm({6.5, 0.5}));
    EXPECT_NEAR(back.at<float>(int(std::lround(border.y)), int(std::lround(border.x))),
                options.paper_white_grey, 1e-3);
  }
  EXPECT_GT(checked, 100);
}

TEST(PlanarRender, SupersampledRenderOfTheSpecAgreesWithTheExactRender) {
  // The exact renderer draws rectangles built from the layout's geometry; the supersampler
  // queries SheetLayout::is_dark. Agreement checks the first against the spec's point query.
  const PinholeCamera camera;
  const auto& layout = a4_layout();
  SheetView view;
  view.in_plane_deg = -52;
  view.tilt_deg = 35;
  view.tilt_axis_deg = 100;
  view = with_min_marker_height(camera, view, layout, 65);
  const auto H = homography_for_view(camera, view, layout.spec());
  PlanarRenderOptions options;
  const cv::Mat exact = render_planar_f32(pattern_of(layout), Face::kFront, H, options);
  SupersampleOptions sampling;
  sampling.samples_per_axis = 8;
  const cv::Mat sampled = render_planar_supersampled(layout, Face::kFront, H, options, sampling);
  cv::Mat diff;
  cv::absdiff(exact, sampled, diff);
  const double range = options.paper_white_grey - options.table_grey;
  // Per edge pixel, point sampling errs by a few per cent of the contrast; on average far less.
  EXPECT_LT(cv::mean(diff)[0], 0.003 * range);
  double worst = 0;
  cv::minMaxLoc(diff, nullptr, &worst);
  EXPECT_LT(worst, 0.15 * range);
  const auto truth = ground_truth(layout, H, camera.image_size);
  double worst_dot = 0, sum_dot = 0;
  int dots = 0;
  for (const auto& t : truth)
    for (const auto& d : t.dots) {
      const Point2 a =
          dark_centroid(exact, d.center_px, options.paper_white_grey, options.ink_grey);
      const Point2 b =
          dark_centroid(sampled, d.center_px, options.paper_white_grey, options.ink_grey);
      EXPECT_LT(distance(a, b), 0.05);
      worst_dot = std::max(worst_dot, distance(a, b));
      sum_dot += distance(a, b), ++dots;
    }
  std::printf(
      "exact vs 8x8 supersampled: mean |diff| %.3f grey, worst %.1f grey; dot centroids "
      "differ by %.4f px on average, %.4f px at worst\n",
      cv::mean(diff)[0], worst, sum_dot / dots, worst_dot);
  // Deterministic for a seed, different for another.
  EXPECT_EQ(
      cv::norm(sampled, render_planar_supersampled(layout, Face::kFront, H, options, sampling),
               cv::NORM_INF),
      0.0);
  sampling.seed = 2;
  EXPECT_GT(
      cv::norm(sampled, render_planar_supersampled(layout, Face::kFront, H, options, sampling),
               cv::NORM_INF),
      0.0);
}

TEST(PlanarRender, RejectsBadSizes) {
  PlanarRenderOptions options;
  options.image_size = {0, 10};
  EXPECT_THROW(render_planar(a4_layout(), Face::kFront, cv::Matx33d::eye(), options),
               std::invalid_argument);
  EXPECT_THROW(to_grey8(cv::Mat(3, 3, CV_64F)), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Image effects

TEST(ImageEffects, NoiseHasTheRequestedSpreadAndIsSeeded) {
  cv::Mat a(960, 1280, CV_32FC1, cv::Scalar(128.0));
  cv::Mat b = a.clone(), c = a.clone();
  add_gaussian_noise(a, 5.0, 42);
  add_gaussian_noise(b, 5.0, 42);
  add_gaussian_noise(c, 5.0, 43);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(a, mean, stddev);
  EXPECT_NEAR(mean[0], 128.0, 0.05);
  EXPECT_NEAR(stddev[0], 5.0, 0.03);
  // 8-bit: rounding adds 1/12 to the variance.
  cv::Mat g8(960, 1280, CV_8UC1, cv::Scalar(128));
  add_gaussian_noise(g8, 5.0, 42);
  cv::meanStdDev(g8, mean, stddev);
  EXPECT_NEAR(stddev[0], std::sqrt(25.0 + 1.0 / 12), 0.03);
  // Adjacent pixels are independent.
  cv::Mat left = a(cv::Rect(0, 0, 1279, 960)) - 128.0, right = a(cv::Rect(1, 0, 1279, 960)) - 128.0;
  EXPECT_LT(std::abs(left.dot(right) / (1279.0 * 960 * 25)), 0.01);
}

TEST(ImageEffects, IlluminationGradientHasTheRequestedRatio) {
  cv::Mat image(960, 1280, CV_32FC1, cv::Scalar(200.0));
  apply_illumination(image, {2.0, 0.0});  // bright on the left, half as bright on the right
  EXPECT_NEAR(image.at<float>(480, 0), 200.0, 1e-3);
  EXPECT_NEAR(image.at<float>(480, 1279), 100.0, 1e-3);
  EXPECT_NEAR(image.at<float>(100, 1279), 100.0, 1e-3);
  EXPECT_NEAR(image.at<float>(480, 1279) / image.at<float>(480, 0) * 2, 1.0, 1e-5);
  // Exponential: the middle is at 1 / sqrt(2).
  const double middle = 0.5 * (image.at<float>(0, 639) + image.at<float>(0, 640));
  EXPECT_NEAR(middle, 200.0 / std::sqrt(2.0), 0.1);

  cv::Mat diagonal(960, 1280, CV_8UC1, cv::Scalar(240));
  apply_illumination(diagonal, {3.0, 90.0});  // top to bottom
  EXPECT_EQ(diagonal.at<std::uint8_t>(0, 500), 240);
  EXPECT_EQ(diagonal.at<std::uint8_t>(959, 500), 80);
  EXPECT_THROW(apply_illumination(diagonal, {0.5, 0.0}), std::invalid_argument);
}

TEST(ImageEffects, BlurSpreadsAStepBySigma) {
  cv::Mat step(64, 256, CV_32FC1, cv::Scalar(50.0));
  step(cv::Rect(128, 0, 128, 64)).setTo(200.0);
  gaussian_blur(step, 2.5);
  // The derivative of a blurred step is the Gaussian: its spread is sigma. Derivative at the cell
  // boundary between x and x + 1 sits at x + 0.5; the step is at 127.5.
  double s0 = 0, s2 = 0, s1 = 0;
  for (int x = 100; x < 155; ++x) {
    const double d = step.at<float>(32, x + 1) - step.at<float>(32, x);
    s0 += d, s1 += d * (x + 0.5), s2 += d * (x + 0.5) * (x + 0.5);
  }
  EXPECT_NEAR(s0, 150.0, 1e-2);
  EXPECT_NEAR(s1 / s0, 127.5, 1e-3);
  EXPECT_NEAR(std::sqrt(s2 / s0 - (s1 / s0) * (s1 / s0)), 2.5, 0.05);
}

// Issue 15: the camera's point-spread function. Sums to 1, centred (a blurred dot's centroid
// does not move), the motion's variance L^2 / 12 along it plus the Gaussian's, the disc's pixel
// coverage its area; shot noise adds variance gain x grey.
TEST(ImageEffects, PointSpreadKernelOfMotionDefocusAndOptics) {
  auto moments = [](const cv::Mat& k, double ux, double uy) {
    const int r = k.rows / 2;
    double sum = 0, along = 0, along2 = 0, across2 = 0;
    for (int y = 0; y < k.rows; ++y)
      for (int x = 0; x < k.cols; ++x) {
        const double w = k.at<float>(y, x), a = (x - r) * ux + (y - r) * uy;
        const double c = -(x - r) * uy + (y - r) * ux;
        sum += w, along += w * a, along2 += w * a * a, across2 += w * c * c;
      }
    return std::array<double, 4>{sum, along, along2, across2};
  };
  const double ux = std::cos(0.7), uy = std::sin(0.7);
  const cv::Mat motion = sim::point_spread_kernel(0.6, {6 * ux, 6 * uy}, 0.0);
  const auto m = moments(motion, ux, uy);
  EXPECT_NEAR(m[0], 1.0, 1e-5);
  EXPECT_NEAR(m[1], 0.0, 1e-5);
  EXPECT_NEAR(m[2], 36.0 / 12 + 0.36, 0.02);  // box of 6 px (sampled at 1/8 px) + Gaussian
  EXPECT_NEAR(m[3], 0.36, 0.02);
  // A disc of radius 2: variance r^2 / 4 in every direction, plus a pixel's 1/12 (each cell holds
  // the disc's coverage of a whole pixel).
  const auto d = moments(sim::point_spread_kernel(0.0, {0, 0}, 2.0), 1, 0);
  EXPECT_NEAR(d[0], 1.0, 1e-5);
  EXPECT_NEAR(d[1], 0.0, 1e-5);
  EXPECT_NEAR(d[2], 1.0 + 1.0 / 12, 0.05);
  EXPECT_NEAR(d[3], 1.0 + 1.0 / 12, 0.05);
  EXPECT_THROW(sim::point_spread_kernel(-1, {0, 0}, 0), std::invalid_argument);
  // Shot noise: variance 0.1 x 200 = 20 on a flat grey of 200.
  cv::Mat flat(200, 200, CV_32FC1, cv::Scalar(200));
  sim::add_gaussian_noise(flat, 0.0, 5, 0.1);
  cv::Scalar mean, stddev;
  cv::meanStdDev(flat, mean, stddev);
  EXPECT_NEAR(stddev[0] * stddev[0], 20.0, 1.0);
  EXPECT_NEAR(mean[0], 200.0, 0.05);
}

TEST(ImageEffects, OccludersCoverTheirAreaAndNothingElse) {
  cv::Mat image(200, 300, CV_32FC1, cv::Scalar(255.0));
  const Occluder disc = disc_occluder({120.3, 90.8}, 30.0, 55.0);
  draw_occluder(image, disc);
  cv::Mat darkness = (255.0 - image) / 200.0;
  EXPECT_NEAR(cv::sum(darkness)[0], std::numbers::pi * 900, 0.5);
  EXPECT_FLOAT_EQ(image.at<float>(90, 120), 55.0f);
  EXPECT_FLOAT_EQ(image.at<float>(90, 160), 255.0f);

  cv::Mat hand_image(480, 640, CV_8UC1, cv::Scalar(200));
  const Occluder hand = hand_occluder({320, 300}, 100, 20, 120.0);
  draw_occluder(hand_image, hand);
  EXPECT_EQ(hand_image.at<std::uint8_t>(300, 320), 120);  // palm
  // A finger tip: 1.0 palm widths along the pointing direction (20 degrees right of up).
  const double a = 20 * std::numbers::pi / 180;
  const int fx = int(std::lround(320 + 100 * (0.12 * std::cos(a) + 1.0 * std::sin(a))));
  const int fy = int(std::lround(300 + 100 * (0.12 * std::sin(a) - 1.0 * std::cos(a))));
  EXPECT_EQ(hand_image.at<std::uint8_t>(fy, fx), 120);
  // Between the fingers, beyond the palm, and far away: untouched.
  EXPECT_EQ(hand_image.at<std::uint8_t>(20, 20), 200);
  const int covered = cv::countNonZero(hand_image != 200);
  EXPECT_GT(covered, 0.75 * 100 * 100);  // palm (pi/4 x 1.2 w^2) plus fingers
  EXPECT_LT(covered, 2.5 * 100 * 100);
}

TEST(ImageEffects, ApplyEffectsIsDeterministic) {
  const PinholeCamera camera;
  SheetView view;
  view.tilt_deg = 30;
  view.distance_mm = 650;
  const auto H = homography_for_view(camera, view, a4_layout().spec());
  const cv::Mat clean = render_planar_f32(pattern_of(a4_layout()), Face::kFront, H);
  ImageEffects effects;
  effects.occluders.push_back(hand_occluder({600, 500}, 120, -30, 140));
  effects.illumination = {1.8, 45};
  effects.blur_sigma_px = 0.8;
  effects.noise_sigma_grey = 3;
  effects.noise_seed = 7;
  cv::Mat a = clean.clone(), b = clean.clone();
  apply_effects(a, effects);
  apply_effects(b, effects);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, clean, cv::NORM_L1) / double(clean.total()), 1.0);
  const cv::Mat a8 = to_grey8(a);
  EXPECT_EQ(a8.type(), CV_8UC1);
  EXPECT_EQ(a8.size(), clean.size());
}

}  // namespace
}  // namespace papertrack::sim
