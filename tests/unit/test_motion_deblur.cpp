// MotionDeblur on rendered sheets (sim::render_planar_f32 with the camera's motion blur): the
// blur it measures against the one rendered, and what deconvolving with it restores.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/image_effects.hpp"
#include "papertrack/sim/planar_render.hpp"
#include "papertrack/sim/planar_view.hpp"
#include "papertrack/vision/mat_view.hpp"
#include "papertrack/vision/motion_deblur.hpp"
#include "support/detection_checks.hpp"

namespace papertrack {
namespace {

// The standard sheet seen nearly face-on, turned by `in_plane_deg`, 56 px markers (the default
// rig's smallest), the optics' Gaussian, `motion` px of motion blur and 1 grey of noise; and the
// 128 px square about the image's centre (the detector's measuring window).
struct Blurred {
  cv::Mat image;
  cv::Rect window;
  cv::Vec2d axis;  // the markers' own axis, bar to bar
};
Blurred render(double in_plane_deg, double motion_along_axis_px) {
  static const markers::SheetLayout layout = markers::SheetLayout::make({});
  const sim::PinholeCamera camera;
  sim::SheetView view;
  view.in_plane_deg = in_plane_deg;
  view.tilt_deg = 8;
  view = sim::with_min_marker_height(camera, view, layout, 56);
  const cv::Matx33d h = sim::homography_for_view(camera, view, layout.spec());
  const cv::Vec2d axis = testing::marker_axis(sim::ground_truth(layout, h, camera.image_size));
  cv::Mat f = sim::render_planar_f32(sim::pattern_of(layout), view.face, h);
  sim::ImageEffects fx;
  fx.blur_sigma_px = 0.6;
  fx.motion_blur_px = {motion_along_axis_px * axis[0], motion_along_axis_px * axis[1]};
  fx.noise_sigma_grey = 1;
  sim::apply_effects(f, fx);
  const cv::Mat grey = sim::to_grey8(f);
  return {grey, cv::Rect(grey.cols / 2 - 64, grey.rows / 2 - 64, 128, 128), axis};
}

// The angle between a blur's direction and an axis (a blur and its reverse are the same),
// degrees.
double direction_error_deg(const vision::LinearBlur& blur, cv::Vec2d axis) {
  const double d = std::atan2(blur.dy_px, blur.dx_px) - std::atan2(axis[1], axis[0]);
  const double half_turns = d / std::numbers::pi;
  return std::abs(half_turns - std::round(half_turns)) * 180.0;
}

// The case the detector deblurs (MarkerDetector's second pass): a blur along the markers' own
// axis, which smears every dot column into the bars. The bars' and dots' comb across the axis
// notches the spectrum too, which is why only the weak side of the structure tensor is searched.
// (At 7 px, about the dot columns' period on these markers, the blur's notch falls on the
// columns' own spectral peak and none is found; at 5 px the bars' comb hides it. Those boxes
// are left as they are.)
TEST(MotionDeblur, MeasuresABlurAlongTheMarkersAxis) {
  vision::MotionDeblur deblur;
  for (const double length : {6.0, 8.0, 10.0})
    for (const double in_plane_deg : {0.0, 35.0, 80.0, 125.0}) {
      const Blurred b = render(in_plane_deg, length);
      const auto blur = deblur.estimate(vision::view_of(b.image(b.window)));
      ASSERT_TRUE(blur) << length << " px, sheet turned " << in_plane_deg << " deg";
      EXPECT_NEAR(blur->length_px(), length, 0.08 * length) << in_plane_deg << " deg";
      EXPECT_LT(direction_error_deg(*blur, b.axis), 8.0) << length << " px, " << in_plane_deg;
    }
}

TEST(MotionDeblur, NeedsAnImageWithContentAndRoomForTheNotch) {
  vision::MotionDeblur deblur;
  const cv::Mat flat(64, 64, CV_8U, cv::Scalar(128));
  EXPECT_FALSE(deblur.estimate(vision::view_of(flat)));
  const cv::Mat tiny(16, 16, CV_8U, cv::Scalar(128));
  EXPECT_FALSE(deblur.estimate(vision::view_of(tiny)));
}

// Deconvolving with the measured blur brings the image back towards the sharp one (the same
// frame without motion) and leaves the ink where it was: the box is centred, its filter real.
TEST(MotionDeblur, DeconvolvingRestoresTheSharpImageWithoutShiftingIt) {
  const Blurred sharp = render(35, 0), blurred = render(35, 6);
  vision::MotionDeblur deblur;
  const cv::Mat window = blurred.image(blurred.window);
  const auto blur = deblur.estimate(vision::view_of(window));
  ASSERT_TRUE(blur);
  cv::Mat restored;
  deblur.deblur(vision::view_of(window), *blur, 0.02, restored);
  ASSERT_EQ(restored.size(), window.size());
  // Away from the window's border, where the image ends.
  const cv::Rect inner(16, 16, 96, 96);
  const cv::Mat truth = sharp.image(sharp.window)(inner);
  const double before = cv::norm(window(inner), truth, cv::NORM_L2);
  const double after = cv::norm(restored(inner), truth, cv::NORM_L2);
  EXPECT_LT(after, 0.7 * before) << "RMS before " << before / 96 << ", after " << after / 96;
  auto ink_centroid = [](const cv::Mat& m) {
    const cv::Moments mo = cv::moments(255 - m);
    return cv::Point2d(mo.m10 / mo.m00, mo.m01 / mo.m00);
  };
  const cv::Point2d shift = ink_centroid(restored(inner)) - ink_centroid(truth);
  EXPECT_LT(std::hypot(shift.x, shift.y), 0.1);
}

}  // namespace
}  // namespace papertrack
