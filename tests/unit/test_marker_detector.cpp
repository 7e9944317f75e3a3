// MarkerDetector on rendered sheets with exact ground truth (sim::render_planar), and on images
// that hold no marker at all.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <string>
#include <tuple>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/image_effects.hpp"
#include "papertrack/sim/planar_render.hpp"
#include "papertrack/sim/planar_view.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "support/detection_checks.hpp"

namespace papertrack {
namespace {

using markers::Face;
using testing::score;
using vision::view_of;

const markers::SheetLayout& sheet() {
  static const markers::SheetLayout layout = markers::SheetLayout::make({});
  return layout;
}

struct Scene {
  sim::SheetView view;
  double min_marker_px = 70;
  sim::ImageEffects effects;
};

struct Frame {
  cv::Mat image;
  std::vector<sim::PlanarMarkerTruth> truth;
};

Frame render(const Scene& scene, const sim::PinholeCamera& camera = {}) {
  const sim::SheetView view =
      sim::with_min_marker_height(camera, scene.view, sheet(), scene.min_marker_px);
  const cv::Matx33d h = sim::homography_for_view(camera, view, sheet().spec());
  cv::Mat f = sim::render_planar_f32(sim::pattern_of(sheet()), view.face, h);
  sim::apply_effects(f, scene.effects);
  return {sim::to_grey8(f), sim::ground_truth(sheet(), h, camera.image_size)};
}

testing::DetectionScore detect_and_score(const Frame& frame, Face face, double tolerance_px) {
  vision::MarkerDetector detector;
  return score(detector.detect(view_of(frame.image)), frame.truth, face, tolerance_px);
}

void expect_all_found(const testing::DetectionScore& s, double rms_limit_px) {
  EXPECT_GT(s.expected, 0);
  EXPECT_EQ(s.found_expected, s.expected) << s;
  EXPECT_EQ(s.wrong_ids, 0) << s;
  EXPECT_EQ(s.wrong_face, 0) << s;
  EXPECT_EQ(s.wrong_dots, 0) << s;
  EXPECT_LT(s.dot_rms_px, rms_limit_px) << s;
}

class AnyRotation : public ::testing::TestWithParam<double> {};
TEST_P(AnyRotation, FindsEveryMarkerWithExactDots) {
  for (const Face face : {Face::kFront, Face::kBack}) {
    Scene scene;
    scene.view.face = face;
    scene.view.in_plane_deg = GetParam();
    const Frame frame = render(scene);
    expect_all_found(detect_and_score(frame, face, 0.3), 0.08);
  }
}
INSTANTIATE_TEST_SUITE_P(InPlane, AnyRotation,
                         ::testing::Values(0.0, 17.0, 45.0, 90.0, 133.0, 180.0, 222.0, 270.0, 315.0,
                                           359.0));

struct TiltCase {
  double tilt_deg, axis_deg, in_plane_deg;
};
class Perspective : public ::testing::TestWithParam<TiltCase> {};
TEST_P(Perspective, UpToSixtyDegreesOfTilt) {
  const TiltCase c = GetParam();
  for (const Face face : {Face::kFront, Face::kBack}) {
    Scene scene;
    scene.view.face = face;
    scene.view.in_plane_deg = c.in_plane_deg;
    scene.view.tilt_deg = c.tilt_deg;
    scene.view.tilt_axis_deg = c.axis_deg;
    // Foreshortening narrows markers by cos(tilt) across the tilt axis, which a marker's height
    // only shows when the axis is horizontal. Keep the narrow side's units >= 2.6 px (a 45 px
    // upright marker): below about 2.3 px the 3x3 median closes the one-unit gaps between dots.
    const double t = c.tilt_deg * CV_PI / 180.0, a = c.axis_deg * CV_PI / 180.0;
    scene.min_marker_px = 45.0 * std::hypot(std::sin(a) / std::cos(t), std::cos(a));
    // A longer lens than the default, so that such markers fit with the whole sheet in front.
    sim::PinholeCamera camera;
    camera.focal_px = 2200;
    const Frame frame = render(scene, camera);
    expect_all_found(detect_and_score(frame, face, 0.4), 0.15);
  }
}
INSTANTIATE_TEST_SUITE_P(Tilts, Perspective,
                         ::testing::Values(TiltCase{30, 0, 10}, TiltCase{45, 90, 200},
                                           TiltCase{60, 0, 0}, TiltCase{60, 90, 0},
                                           TiltCase{60, 45, 30}, TiltCase{60, 135, 250}));

class MarkerHeight : public ::testing::TestWithParam<double> {};
TEST_P(MarkerHeight, FromFortyToTwoHundredFiftyPixels) {
  // Facing the camera at the distance that shows every marker this tall; for large markers only
  // the middle of the sheet is in view, and every marker wholly inside must be found.
  const sim::PinholeCamera camera;
  sim::SheetView view;
  view.in_plane_deg = 12;
  view.distance_mm = camera.focal_px * sheet().markers()[0].height_mm / GetParam();
  const cv::Matx33d h = sim::homography_for_view(camera, view, sheet().spec());
  const Frame frame{sim::render_planar(sheet(), Face::kFront, h),
                    sim::ground_truth(sheet(), h, camera.image_size)};
  EXPECT_NEAR(frame.truth[0].height_px, GetParam(), 0.5);
  expect_all_found(detect_and_score(frame, Face::kFront, 0.4), 0.1);
}
INSTANTIATE_TEST_SUITE_P(Heights, MarkerHeight,
                         ::testing::Values(40.0, 60.0, 100.0, 160.0, 250.0, 400.0));

struct EffectsCase {
  const char* name;
  double blur_sigma_px, noise_sigma_grey, illumination_ratio, min_marker_px;
};
class CameraEffects : public ::testing::TestWithParam<EffectsCase> {};
TEST_P(CameraEffects, BlurNoiseAndUnevenLight) {
  const EffectsCase c = GetParam();
  for (const Face face : {Face::kFront, Face::kBack}) {
    for (std::uint32_t seed : {11u, 12u}) {
      Scene scene;
      scene.view.face = face;
      scene.view.in_plane_deg = 33;
      scene.view.tilt_deg = 35;
      scene.view.tilt_axis_deg = 60;
      scene.min_marker_px = c.min_marker_px;
      scene.effects.blur_sigma_px = c.blur_sigma_px;
      scene.effects.noise_sigma_grey = c.noise_sigma_grey;
      scene.effects.illumination = {c.illumination_ratio, 30.0};
      scene.effects.noise_seed = seed;
      const Frame frame = render(scene);
      // Dots of 2-3 px under blur and noise: their centres scatter by a tenth of a pixel.
      expect_all_found(detect_and_score(frame, face, 0.8), 0.2);
    }
  }
}
// Each effect at its limit on small markers, and all of them together on 60 px markers. (All
// together on 50 px markers loses markers at the dark end, where the white margin between the
// sheet's last row and its edge blurs shut: see docs/benchmarks.md.)
INSTANTIATE_TEST_SUITE_P(
    Limits, CameraEffects,
    ::testing::Values(EffectsCase{"blur", 1.0, 0, 1, 45}, EffectsCase{"noise", 0, 8, 1, 45},
                      EffectsCase{"light", 0, 0, 2, 45}, EffectsCase{"all", 1.0, 8, 2, 60}),
    [](const ::testing::TestParamInfo<EffectsCase>& p) { return std::string(p.param.name); });

// Blurred frames scored together: markers found, and the dots' offsets along the blur.
struct BlurScore {
  int expected = 0, found = 0, dots = 0;
  double along_sum = 0;

  // Detects `frame` and checks that it reads no marker wrongly: no wrong id or face, every
  // reported marker within 2 px of its own centre (not another's place). `context` names the
  // frame in failures.
  void add(const Frame& frame, Face face, cv::Vec2d blur_direction, const std::string& context) {
    vision::MarkerDetector detector;
    const auto markers = detector.detect(view_of(frame.image));
    const testing::DetectionScore s = score(markers, frame.truth, face, 1.5);
    EXPECT_EQ(s.wrong_ids, 0) << context << ": " << s;
    EXPECT_EQ(s.wrong_face, 0) << context << ": " << s;
    EXPECT_LT(s.center_max_px, 2.0) << context << ": " << s;
    expected += s.expected;
    found += s.found_expected;
    for (const auto& m : markers)
      for (const auto& t : frame.truth)
        if (t.id == m.id)
          for (const auto& d : m.dots())
            for (const auto& td : t.dots)
              if (td.bar == d.bar && td.index == d.index) {
                along_sum += (d.center_px.x - td.center_px.x) * blur_direction[0] +
                             (d.center_px.y - td.center_px.y) * blur_direction[1];
                ++dots;
              }
  }
  double mean_along() const { return dots ? along_sum / dots : 0.0; }
};

// Issue 15: 6 px of linear motion blur (the sheet lifted at tens of cm/s in a 10 ms exposure)
// in eight directions, 60 px markers, front and back: markers whose dots the blur merged with
// each other or with the bars are read by the second pass; none is ever read as another marker
// (a wrong id, or a right one at another marker's place); dot centres are not moved along the
// blur. Before the second pass and the empty-place check: 49 % found, 35 false ids in 16 frames.
TEST(MarkerDetector, SixPixelsOfMotionBlurInAnyDirection) {
  BlurScore total;
  for (int k = 0; k < 8; ++k) {
    const double direction = k * std::numbers::pi / 4 + 0.3;
    const Face face = k % 2 ? Face::kBack : Face::kFront;
    Scene scene;
    scene.view.face = face;
    scene.view.in_plane_deg = 33;
    scene.view.tilt_deg = 25;
    scene.view.tilt_axis_deg = 60;
    scene.min_marker_px = 60;
    scene.effects.blur_sigma_px = 0.6;
    scene.effects.motion_blur_px = {6 * std::cos(direction), 6 * std::sin(direction)};
    scene.effects.noise_sigma_grey = 2;
    scene.effects.noise_seed = 20u + static_cast<std::uint32_t>(k);
    total.add(render(scene), face, {std::cos(direction), std::sin(direction)},
              "direction " + std::to_string(k));
  }
  std::printf("6 px motion blur, 8 directions: %d of %d found, dot mean along %+.4f px\n",
              total.found, total.expected, total.mean_along());
  EXPECT_GE(total.found, 0.9 * total.expected);
  ASSERT_GT(total.dots, 0);
  EXPECT_LT(std::abs(total.mean_along()), 0.05);
}

// Issue 15: 6 px of motion blur along the markers' own axis (bar to bar), the case the
// thresholds cannot read: each dot column becomes a square wave of a 2-unit period smeared by a
// box of nearly that period, with 5-25 % of its contrast left. The second pass measures the
// blur on the box's surroundings and deconvolves the box (MotionDeblur). Eight views, 55-58 px
// markers, 4-32 degrees of tilt; never another marker's id or place; dot centres not moved along
// the blur. Before the deblurring: 197 of 240 found; with it 227. Front faces only: on a back
// face blurred along its axis the white A's one-unit ends fade into the black paper, no region
// encloses the marker and no box of it reaches the second pass (docs/accuracy.md).
TEST(MarkerDetector, SixPixelsOfMotionBlurAlongTheMarkersAxis) {
  BlurScore total;
  for (int k = 0; k < 8; ++k) {
    Scene scene;
    scene.view.face = Face::kFront;
    scene.view.in_plane_deg = 17 + 43 * k;
    scene.view.tilt_deg = 4 + 4 * k;
    scene.view.tilt_axis_deg = 25 * k;
    scene.min_marker_px = 55 + k % 4;
    scene.effects.blur_sigma_px = 0.6;
    scene.effects.noise_sigma_grey = 1;
    scene.effects.noise_seed = 60u + static_cast<std::uint32_t>(k);
    const cv::Vec2d axis = testing::marker_axis(render(scene).truth);
    scene.effects.motion_blur_px = {6 * axis[0], 6 * axis[1]};
    total.add(render(scene), Face::kFront, axis, "view " + std::to_string(k));
  }
  std::printf(
      "6 px motion blur along the markers' axis, 8 views: %d of %d found, dot mean along "
      "%+.4f px\n",
      total.found, total.expected, total.mean_along());
  EXPECT_GE(total.found, 0.92 * total.expected);
  ASSERT_GT(total.dots, 0);
  EXPECT_LT(std::abs(total.mean_along()), 0.05);
}

// Issue 15: defocus, a disc of 3 px radius (about one marker unit on 60 px markers), in eight
// views, front and back: the bars' gaps and dots keep about a fifth of their contrast around a
// level that drifts with the local density of ink; the second pass's threshold over two units
// of the box reads them. Never another marker's id or place. 162 of 240 found before that
// try, 239 with it.
TEST(MarkerDetector, ThreePixelsOfDefocus) {
  int expected = 0, found = 0;
  for (int k = 0; k < 8; ++k) {
    const Face face = k % 2 ? Face::kBack : Face::kFront;
    Scene scene;
    scene.view.face = face;
    scene.view.in_plane_deg = 20 + 41 * k;
    scene.view.tilt_deg = 5 * k;
    scene.view.tilt_axis_deg = 30 + 17 * k;
    scene.min_marker_px = 60;
    scene.effects.blur_sigma_px = 0.6;
    scene.effects.defocus_radius_px = 3;
    scene.effects.noise_sigma_grey = 2;
    scene.effects.noise_seed = 40u + static_cast<std::uint32_t>(k);
    const Frame frame = render(scene);
    vision::MarkerDetector detector;
    const testing::DetectionScore s =
        score(detector.detect(view_of(frame.image)), frame.truth, face, 1.5);
    EXPECT_EQ(s.wrong_ids, 0) << "view " << k << ": " << s;
    EXPECT_EQ(s.wrong_face, 0) << "view " << k << ": " << s;
    EXPECT_LT(s.center_max_px, 2.0) << "view " << k << ": " << s;
    expected += s.expected;
    found += s.found_expected;
  }
  std::printf("3 px defocus, 8 views: %d of %d found\n", found, expected);
  EXPECT_GE(found, 0.9 * expected);
}

TEST(MarkerDetector, OcclusionLosesOnlyTheOccludedMarkers) {
  Scene scene;
  scene.view.in_plane_deg = 8;
  scene.min_marker_px = 70;
  const sim::PinholeCamera camera;
  const sim::SheetView view = sim::with_min_marker_height(camera, scene.view, sheet(), 70);
  const cv::Matx33d h = sim::homography_for_view(camera, view, sheet().spec());
  auto truth = sim::ground_truth(sheet(), h, camera.image_size);
  // A hand over the centre of marker 7 and a disc over marker 22.
  const sim::Occluder hand = sim::hand_occluder(truth[7].center_px, 90, 20, 150);
  const sim::Occluder disc = sim::disc_occluder(truth[22].center_px, 25, 60);
  cv::Mat f = sim::render_planar_f32(sim::pattern_of(sheet()), Face::kFront, h);
  sim::draw_occluder(f, hand);
  sim::draw_occluder(f, disc);
  const cv::Mat image = sim::to_grey8(f);
  vision::MarkerDetector detector;
  const auto found = detector.detect(view_of(image));
  const auto s = score(found, truth, Face::kFront, 0.3);
  EXPECT_EQ(s.wrong_ids, 0) << s;
  EXPECT_EQ(s.wrong_dots, 0) << s;
  std::set<int> ids;
  for (const auto& m : found)
    ids.insert(m.id);
  EXPECT_FALSE(ids.count(truth[7].id));
  EXPECT_FALSE(ids.count(truth[22].id));
  // Every marker the occluders do not touch is still there: those whose box, grown by a few
  // pixels, stays clear of both occluders' bounding boxes.
  std::vector<cv::Rect2d> occluded_boxes;
  for (const sim::Occluder* o : {&hand, &disc}) {
    std::vector<cv::Point2f> pts;
    for (const auto& poly : o->polygons_px)
      for (const auto& p : poly)
        pts.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    occluded_boxes.push_back(cv::boundingRect(pts));
  }
  int untouched = 0;
  for (const auto& m : sheet().markers()) {
    std::vector<cv::Point2f> corners;
    for (const auto& [x, y] :
         {std::pair{0.0, 0.0}, {m.width_mm, 0.0}, {0.0, m.height_mm}, {m.width_mm, m.height_mm}}) {
      const auto p = sim::project(h, {m.origin_mm.x + x, m.origin_mm.y + y});
      corners.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    }
    cv::Rect2d box = cv::boundingRect(corners);
    box = cv::Rect2d(box.x - 4, box.y - 4, box.width + 8, box.height + 8);
    bool touched = false;
    for (const auto& o : occluded_boxes)
      touched |= (box & o).area() > 0;
    if (!touched) {
      ++untouched;
      EXPECT_TRUE(ids.count(m.id)) << "marker " << m.id << " lost";
    }
  }
  EXPECT_GT(untouched, 15);
}

TEST(MarkerDetector, MarkersCutByTheImageBorderAreNotReported) {
  Scene scene;
  scene.min_marker_px = 150;  // the sheet overflows the frame on every side
  const Frame frame = render(scene);
  vision::MarkerDetector detector;
  const auto found = detector.detect(view_of(frame.image));
  const auto s = score(found, frame.truth, Face::kFront, 0.4);
  EXPECT_EQ(s.found_expected, static_cast<int>(found.size())) << "a cut marker was reported";
  EXPECT_EQ(s.found_expected, s.expected) << s;
  EXPECT_LT(s.expected, static_cast<int>(frame.truth.size()));
}

TEST(MarkerDetector, FrontAndBackDotsAreTheSamePaperPoints) {
  // The same dot (id, bar, index) seen on the front and on the back must map to one paper point.
  std::map<std::tuple<int, int, int>, markers::Point2> paper_of_front;
  for (const Face face : {Face::kFront, Face::kBack}) {
    const sim::PinholeCamera camera;
    sim::SheetView view;
    view.face = face;
    view.in_plane_deg = 25;
    view.tilt_deg = 30;
    view = sim::with_min_marker_height(camera, view, sheet(), 60);
    const cv::Matx33d h = sim::homography_for_view(camera, view, sheet().spec());
    const cv::Mat image = sim::render_planar(sheet(), face, h);
    vision::MarkerDetector detector;
    const auto found = detector.detect(view_of(image));
    ASSERT_EQ(found.size(), sheet().markers().size());
    const cv::Matx33d paper_H_image = h.inv();
    int compared = 0;
    for (const auto& m : found) {
      for (const auto& d : m.dots()) {
        const markers::Point2 p = sim::project(paper_H_image, d.center_px);
        const auto key = std::tuple{m.id, d.bar, d.index};
        if (face == Face::kFront) {
          paper_of_front[key] = p;
        } else {
          ASSERT_TRUE(paper_of_front.count(key));
          EXPECT_NEAR(paper_of_front[key].x, p.x, 0.1);
          EXPECT_NEAR(paper_of_front[key].y, p.y, 0.1);
          ++compared;
        }
      }
    }
    if (face == Face::kBack) {
      EXPECT_EQ(compared, static_cast<int>(paper_of_front.size()));
    }
  }
}

// --- Images with no marker: nothing may be reported. ---

cv::Mat noise_image(unsigned seed, double blur) {
  cv::Mat m(960, 1280, CV_8U);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  if (blur > 0) cv::GaussianBlur(m, m, cv::Size(), blur);
  return m;
}

// Multi-octave value noise: blotches at every scale, like a cluttered natural scene.
cv::Mat fractal_image(unsigned seed) {
  cv::Mat acc(960, 1280, CV_32F, cv::Scalar(0));
  cv::RNG rng(seed);
  double amplitude = 1.0;
  for (int cells = 4; cells <= 512; cells *= 2, amplitude *= 0.6) {
    cv::Mat coarse(cells * 3 / 4 + 1, cells + 1, CV_32F);
    rng.fill(coarse, cv::RNG::UNIFORM, -1.0, 1.0);
    cv::Mat up;
    cv::resize(coarse, up, acc.size(), 0, 0, cv::INTER_CUBIC);
    acc += up * amplitude;
  }
  cv::Mat out;
  cv::normalize(acc, acc, 0, 255, cv::NORM_MINMAX);
  acc.convertTo(out, CV_8U);
  return out;
}

// Text, boxes, rings and grids: man-made clutter with many nested regions.
cv::Mat clutter_image(unsigned seed) {
  cv::Mat m(960, 1280, CV_8U, cv::Scalar(200));
  cv::RNG rng(seed);
  const char* words[] = {"Bielefeld",    "paper 0x1 8:8 %", "OOO ooo 888 BBB",
                         "#### @@@ &&&", "marker? no.",     "1112 1123 2345"};
  for (int k = 0; k < 120; ++k) {
    const cv::Point p(rng.uniform(0, 1280), rng.uniform(0, 960));
    const int kind = rng.uniform(0, 4);
    const int grey = rng.uniform(0, 2) ? rng.uniform(0, 60) : rng.uniform(180, 256);
    if (kind == 0)
      cv::putText(m, words[rng.uniform(0, 6)], p, rng.uniform(0, 8), rng.uniform(0.5, 3.0),
                  cv::Scalar(grey), rng.uniform(1, 4), cv::LINE_AA);
    else if (kind == 1)
      cv::rectangle(m, p, p + cv::Point(rng.uniform(10, 150), rng.uniform(10, 150)),
                    cv::Scalar(grey), rng.uniform(1, 12), cv::LINE_AA);
    else if (kind == 2)
      cv::circle(m, p, rng.uniform(5, 80), cv::Scalar(grey), rng.uniform(-1, 10), cv::LINE_AA);
    else
      for (int g = 0; g < 5; ++g)
        cv::line(m, p + cv::Point(g * 12, 0), p + cv::Point(g * 12, 60), cv::Scalar(grey), 3);
  }
  cv::GaussianBlur(m, m, cv::Size(), 0.8);
  return m;
}

TEST(MarkerDetector, NothingInNoiseBlankOrClutteredImages) {
  std::vector<std::pair<std::string, cv::Mat>> images;
  images.emplace_back("blank white", cv::Mat(960, 1280, CV_8U, cv::Scalar(255)));
  images.emplace_back("blank black", cv::Mat(960, 1280, CV_8U, cv::Scalar(0)));
  images.emplace_back("blank grey", cv::Mat(960, 1280, CV_8U, cv::Scalar(128)));
  for (unsigned seed = 1; seed <= 3; ++seed) {
    images.emplace_back("white noise", noise_image(seed, 0));
    images.emplace_back("blurred noise", noise_image(seed, 1.0 + seed));
    images.emplace_back("fractal", fractal_image(seed));
    images.emplace_back("clutter", clutter_image(seed));
  }
  vision::MarkerDetector detector;
  for (const auto& [name, image] : images) {
    const auto found = detector.detect(view_of(image));
    EXPECT_TRUE(found.empty()) << name << ": " << found.size() << " false markers, first id "
                               << (found.empty() ? 0 : found[0].id);
  }
}

// --- Hand-built markers: the topology rules of markers.md. ---

// Draws a marker with axis-aligned rectangles at `unit` px per unit, optionally broken.
cv::Mat drawn_marker(const markers::MarkerCode& code, int unit, int extra_dots_in_bar = -1,
                     bool dot_with_hole = false) {
  cv::Mat m(30 * unit, 30 * unit, CV_8U, cv::Scalar(230));
  const cv::Point origin(8 * unit, 6 * unit);
  auto box = [&](double x0, double y0, double x1, double y1, int grey) {
    cv::rectangle(m,
                  cv::Rect(origin + cv::Point(cvRound(x0 * unit), cvRound(y0 * unit)),
                           cv::Size(cvRound((x1 - x0) * unit), cvRound((y1 - y0) * unit))),
                  cv::Scalar(grey), cv::FILLED);
  };
  box(0, 0, 13, 17, 25);
  for (int i = 0; i < 4; ++i) {
    box(1, 4 * i + 1, 12, 4 * i + 4, 230);
    const int n = code.counts[i];
    for (int j = 0; j < n; ++j) {
      const double x = markers::dot_left_units(n, j);
      box(x, 4 * i + 2, x + 1, 4 * i + 3, 25);
      if (dot_with_hole && i == 3 && j == 0)
        box(x + 0.35, 4 * i + 2.35, x + 0.65, 4 * i + 2.65, 230);
    }
    if (i == extra_dots_in_bar)  // squeeze in a sixth dot
      box(1.2, 4 * i + 2, 1.8, 4 * i + 3, 25);
  }
  return m;
}

TEST(MarkerDetector, TopologyRules) {
  const markers::MarkerCode code{{1, 3, 5, 5}};  // 14 dots: invalid (even), so use (1,3,4,5)
  const markers::MarkerCode valid{{1, 3, 4, 5}};
  ASSERT_FALSE(markers::is_valid_code(code));
  ASSERT_TRUE(markers::is_valid_code(valid));
  vision::MarkerDetector detector;
  {  // positive control: a hand-drawn valid marker is read, with its id
    const cv::Mat m = drawn_marker(valid, 12);
    const auto found = detector.detect(view_of(m));
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].id, markers::marker_id(valid));
    EXPECT_EQ(found[0].dot_count, valid.total_dots());
  }
  {  // a bar with six dots
    const cv::Mat m = drawn_marker(valid, 12, 3);
    EXPECT_TRUE(detector.detect(view_of(m)).empty());
  }
  {  // a dot with a child region
    const cv::Mat m = drawn_marker(valid, 12, -1, true);
    EXPECT_TRUE(detector.detect(view_of(m)).empty());
  }
  {  // an even number of dots: one dot missing from a valid code is never another marker
    const cv::Mat m = drawn_marker(code, 12);
    EXPECT_TRUE(detector.detect(view_of(m)).empty());
  }
}

// Sheets drawn by someone else: markers straight from markers.md at the minimum gap of one unit,
// round dots, non-square units, either face (the back drawn as seen from behind: mirrored and
// inverted), anti-aliased by area and blurred. Every marker must be read, with its dots in place.
struct DrawnCase {
  double unit_x_px, unit_y_px;
  bool round_dots, back;
};
class IndependentlyDrawnSheet : public ::testing::TestWithParam<DrawnCase> {};
TEST_P(IndependentlyDrawnSheet, EveryMarkerAtTheMinimumGap) {
  const DrawnCase c = GetParam();
  constexpr int kSuper = 4, kWidth = 1280, kHeight = 960;
  const int ink = c.back ? 230 : 25, paper = c.back ? 25 : 230;
  cv::Mat big(kHeight * kSuper, kWidth * kSuper, CV_8U, cv::Scalar(paper));
  struct Truth {
    int id;
    markers::Point2 center_px;
    std::vector<std::tuple<int, int, markers::Point2>> dots;  // bar, index, centre px
  };
  std::vector<Truth> truth;
  const auto codes = markers::valid_codes();
  const double gap_units = 1.0;
  for (int row = 0;; ++row) {
    const double oy = 12 + row * (17 + gap_units) * c.unit_y_px;
    if (oy + 17 * c.unit_y_px > kHeight - 12) break;
    for (int col = 0;; ++col) {
      const double ox = 12 + col * (13 + gap_units) * c.unit_x_px;
      if (ox + 13 * c.unit_x_px > kWidth - 12) break;
      const markers::MarkerCode code = codes[(truth.size() * 7) % codes.size()];
      Truth t{markers::marker_id(code), {}, {}};
      // A box [x0, x1) x [y0, y1) in marker units, drawn on the supersampled canvas; returns the
      // centre of what was drawn in the final image's pixel coordinates.
      auto box = [&](double x0, double y0, double x1, double y1, int grey, bool round) {
        const cv::Point p0(cvRound((ox + x0 * c.unit_x_px) * kSuper),
                           cvRound((oy + y0 * c.unit_y_px) * kSuper));
        const cv::Point p1(cvRound((ox + x1 * c.unit_x_px) * kSuper) - 1,
                           cvRound((oy + y1 * c.unit_y_px) * kSuper) - 1);
        if (round)
          cv::ellipse(big, (p0 + p1) / 2, cv::Size((p1.x - p0.x) / 2, (p1.y - p0.y) / 2), 0, 0, 360,
                      cv::Scalar(grey), cv::FILLED);
        else
          cv::rectangle(big, p0, p1, cv::Scalar(grey), cv::FILLED);
        const double cx =
            (round ? (p0.x + p1.x) / 2 + 0.5 : (p0.x + p1.x + 1) / 2.0) / kSuper - 0.5;
        const double cy =
            (round ? (p0.y + p1.y) / 2 + 0.5 : (p0.y + p1.y + 1) / 2.0) / kSuper - 0.5;
        return markers::Point2{c.back ? kWidth - 1 - cx : cx, cy};
      };
      box(0, 0, 13, 17, ink, false);
      for (int i = 0; i < 4; ++i) {
        box(1, 4 * i + 1, 12, 4 * i + 4, paper, false);
        const int n = code.counts[i];
        for (int j = 0; j < n; ++j) {
          const double x = markers::dot_left_units(n, j);
          t.dots.emplace_back(i, j, box(x, 4 * i + 2, x + 1, 4 * i + 3, ink, c.round_dots));
        }
      }
      const double cx = ox + 6.5 * c.unit_x_px - 0.5;
      t.center_px = {c.back ? kWidth - 1 - cx : cx, oy + 8.5 * c.unit_y_px - 0.5};
      truth.push_back(t);
    }
  }
  cv::Mat image;
  cv::resize(big, image, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_AREA);
  cv::GaussianBlur(image, image, cv::Size(), 0.8);
  if (c.back) cv::flip(image, image, 1);
  vision::MarkerDetector detector;
  const auto found = detector.detect(view_of(image));
  ASSERT_GE(truth.size(), 6u);
  EXPECT_EQ(found.size(), truth.size());
  for (const auto& t : truth) {
    const bool seen = std::any_of(found.begin(), found.end(), [&](const auto& m) {
      return std::hypot(t.center_px.x - m.center_px.x, t.center_px.y - m.center_px.y) < 1.0;
    });
    EXPECT_TRUE(seen) << "marker " << t.id << " at (" << t.center_px.x << ", " << t.center_px.y
                      << ") not found";
  }
  for (const auto& m : found) {
    // Ids repeat on a sheet this dense: the drawn marker is the nearest one.
    const auto t =
        std::min_element(truth.begin(), truth.end(), [&](const Truth& a, const Truth& b) {
          return std::hypot(a.center_px.x - m.center_px.x, a.center_px.y - m.center_px.y) <
                 std::hypot(b.center_px.x - m.center_px.x, b.center_px.y - m.center_px.y);
        });
    ASSERT_LT(std::hypot(t->center_px.x - m.center_px.x, t->center_px.y - m.center_px.y), 1.0);
    ASSERT_EQ(t->id, m.id) << "misread";
    EXPECT_EQ(m.face, c.back ? Face::kBack : Face::kFront);
    ASSERT_EQ(m.dot_count, static_cast<int>(t->dots.size()));
    for (const auto& d : m.dots()) {
      const auto& [bar, index, centre] = t->dots[&d - m.dots().data()];
      EXPECT_EQ(d.bar, bar);
      EXPECT_EQ(d.index, index);
      // Round dots are drawn on a whole-pixel grid of the supersampled canvas.
      EXPECT_NEAR(d.center_px.x, centre.x, 0.3) << m.id << " " << bar << "." << index;
      EXPECT_NEAR(d.center_px.y, centre.y, 0.3) << m.id << " " << bar << "." << index;
    }
  }
}
INSTANTIATE_TEST_SUITE_P(
    Drawn, IndependentlyDrawnSheet,
    ::testing::Values(DrawnCase{3, 3, false, false}, DrawnCase{3, 3, true, false},
                      DrawnCase{3, 3, true, true}, DrawnCase{4, 5, true, false},
                      DrawnCase{7, 9, true, false}, DrawnCase{10, 8, true, true},
                      DrawnCase{15, 15, false, false}, DrawnCase{25, 25, true, true}));

TEST(MarkerDetector, RejectsEmptyImages) {
  vision::MarkerDetector detector;
  EXPECT_THROW(detector.detect({}), std::invalid_argument);
}

}  // namespace
}  // namespace papertrack
