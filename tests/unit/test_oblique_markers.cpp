// MarkerDetector on markers seen far from their normal (issue 10): a bent sheet rendered by
// sim::MeshRenderer, as bench/view_angle_accuracy draws it, scored against
// sim::compute_ground_truth.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "papertrack/geometry/default_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/ground_truth.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/sheet_shapes.hpp"
#include "papertrack/vision/marker_detector.hpp"
#include "papertrack/vision/mat_view.hpp"

namespace papertrack {
namespace {

constexpr double kPi = std::numbers::pi;

const markers::SheetLayout& sheet() {
  static const markers::SheetLayout layout = markers::SheetLayout::make({});
  return layout;
}

struct View {
  double angle_deg = 0;    // line of sight to the sheet's centre from its normal
  double azimuth_deg = 0;  // of the camera about that normal
  double bend_radius_mm = 0;
  bool bend_across_x = false;  // generators along paper y
  markers::Face face = markers::Face::kFront;
};

struct Counts {
  int fully_visible = 0, found = 0, false_ids = 0;
};

Counts detect_view(const View& v, sim::MeshRenderer& renderer, double min_angle_deg,
                   double max_angle_deg) {
  const double w = sheet().spec().width_mm, h = sheet().spec().height_mm;
  const sim::SheetPlacement placement = sim::table_placement(w, h, 0.0, 0.0, 0.3, v.face);
  sim::WorldState world;
  if (v.bend_radius_mm > 0) {
    sim::GeneratorBend bend;
    bend.origin_mm = {0.5 * w, 0.5 * h};
    bend.across_angle_rad = v.bend_across_x ? 0.0 : 0.5 * kPi;
    bend.profile = sim::BendProfile({{-(w + h), w + h, 1.0 / v.bend_radius_mm}});
    world.sheet = sim::bent_mesh(w, h, 43, 60, placement, bend);
  } else {
    world.sheet = sim::flat_mesh(w, h, 2, 2, placement);
  }
  const geometry::CameraIntrinsics intrinsics = geometry::make_default_rig()[0].intrinsics();
  const Eigen::Vector3d centre = world.sheet.point_m(0.5 * w, 0.5 * h);
  // A face-on marker would be 60 px tall.
  const double distance_m = 1e-3 * sheet().markers().front().height_mm * intrinsics.fy / 60.0;
  const double t = v.angle_deg * kPi / 180, a = v.azimuth_deg * kPi / 180;
  const Eigen::Vector3d position =
      centre + distance_m * Eigen::Vector3d(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a),
                                            std::cos(t));
  const geometry::PinholeCamera camera(
      "oblique", intrinsics, geometry::look_at(position, centre, Eigen::Vector3d(1, 1, 0)));
  const sim::FrameTruth truth =
      sim::compute_ground_truth(world, sheet(), std::vector<geometry::PinholeCamera>{camera});
  sim::FrameEffects effects;
  effects.blur_sigma_px = 0.6;
  effects.noise_sigma_grey = 2.0;
  const cv::Mat image = renderer.render(world, camera, effects, 3u);
  vision::MarkerDetector detector;
  const auto found = detector.detect(vision::view_of(image));
  const sim::CameraTruth& cam = truth.cameras[0];
  Counts c;
  // Only markers whose own centre is seen from within max_angle_deg of its normal are expected
  // (on a rolled sheet the markers' angles differ from the centre's).
  auto expected = [&](std::size_t k) {
    const double angle_deg = cam.points[truth.markers[k].first_point].view_angle_rad * 180 / kPi;
    return cam.markers[k].fully_visible && angle_deg >= min_angle_deg && angle_deg <= max_angle_deg;
  };
  for (std::size_t k = 0; k < truth.markers.size(); ++k)
    c.fully_visible += expected(k);
  for (const auto& m : found) {
    bool right = false;
    for (std::size_t k = 0; k < truth.markers.size(); ++k) {
      const Eigen::Vector2d p = cam.points[truth.markers[k].first_point].pixel_px;
      if (truth.markers[k].marker_id == m.id &&
          std::hypot(p.x() - m.center_px.x, p.y() - m.center_px.y) <= 5.0) {
        right = true;  // also when not wholly in view: a right id is not false
        c.found += expected(k);
      }
    }
    c.false_ids += !right;
  }
  return c;
}

// A sheet rolled to 80 mm radius (as the hanging sheet of the pick-up is), seen at 45 and 55
// degrees from 8 azimuths, bent either way; the markers seen at 45-60 degrees from their own
// normal count. Across the generators a bar's scale changes by up to 1.7 times from end to end,
// which put dots of the marker's single affine frame a unit off (dot_place), and the one-unit
// gaps are 1.5-2 px wide, which the 3x3 median closes: 183 of these 224 were found before the
// bars' own frames with one shared projective scale change, 193 with them, 206 with the second
// pass also reading its crops without the median.
TEST(ObliqueMarkers, RolledSheetAtFortyFiveToSixtyDegreesWithRightIds) {
  sim::MeshRenderer renderer(sheet());
  Counts all;
  for (const double angle : {45.0, 55.0})
    for (const bool across_x : {false, true})
      for (double azimuth = 0; azimuth < 360; azimuth += 45) {
        View v;
        v.angle_deg = angle;
        v.azimuth_deg = azimuth;
        v.bend_radius_mm = 80;
        v.bend_across_x = across_x;
        const Counts c = detect_view(v, renderer, 45.0, 60.0);
        all.fully_visible += c.fully_visible, all.found += c.found, all.false_ids += c.false_ids;
      }
  EXPECT_EQ(all.fully_visible, 224);
  EXPECT_GE(all.found, 200) << all.found << " of " << all.fully_visible;
  EXPECT_EQ(all.false_ids, 0);
}

// Flat, front and back, from 0 to 75 degrees: never a false id, and every marker found up to 55.
TEST(ObliqueMarkers, NoFalseIdFromZeroToSeventyFiveDegrees) {
  sim::MeshRenderer renderer(sheet());
  for (const double angle : {0.0, 30.0, 55.0, 65.0, 70.0, 75.0})
    for (const markers::Face face : {markers::Face::kFront, markers::Face::kBack})
      for (const double bend : {0.0, 80.0}) {
        View v;
        v.angle_deg = angle;
        v.azimuth_deg = 30 + angle;
        v.face = face;
        v.bend_radius_mm = bend;
        const Counts c = detect_view(v, renderer, 0.0, 55.0);
        EXPECT_EQ(c.false_ids, 0) << angle << " deg, bend " << bend;
        if (angle <= 55 && bend == 0) {
          EXPECT_EQ(c.found, c.fully_visible) << angle << " deg, bend " << bend;
        }
      }
}

}  // namespace
}  // namespace papertrack
