#include "papertrack/sim/planar_view.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace papertrack::sim {
namespace {

double radians(double degrees) {
  return degrees * std::numbers::pi / 180.0;
}

// Rotation by `angle` about the unit axis `a` (Rodrigues).
cv::Matx33d axis_angle(cv::Vec3d a, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const cv::Matx33d cross(0, -a[2], a[1], a[2], 0, -a[0], -a[1], a[0], 0);
  return c * cv::Matx33d::eye() + s * cross + (1 - c) * (a * a.t());
}

bool inside(Point2 p, cv::Size size, double margin) {
  return p.x >= margin && p.y >= margin && p.x <= size.width - 1 - margin &&
         p.y <= size.height - 1 - margin;
}

}  // namespace

cv::Matx33d PinholeCamera::intrinsics() const {
  return {focal_px, 0, principal_point_px.x, 0, focal_px, principal_point_px.y, 0, 0, 1};
}

cv::Matx33d homography_for_view(const PinholeCamera& camera, const SheetView& view,
                                const markers::SheetSpec& sheet) {
  const Point2 pivot = view.pivot_mm.value_or(Point2{sheet.width_mm / 2, sheet.height_mm / 2});
  const cv::Matx33d flip =
      view.face == Face::kBack ? cv::Matx33d(-1, 0, 0, 0, 1, 0, 0, 0, -1) : cv::Matx33d::eye();
  const cv::Matx33d in_plane = axis_angle({0, 0, 1}, radians(view.in_plane_deg));
  const double axis = radians(view.tilt_axis_deg);
  const cv::Matx33d tilt = axis_angle({std::cos(axis), std::sin(axis), 0}, radians(view.tilt_deg));
  const cv::Matx33d camera_R_paper = tilt * in_plane * flip;
  // camera point = R (p - pivot) + d K^-1 (u, v, 1) for the paper point p = (x, y, 0), where
  // (u, v) is the pivot's image point.
  const Point2 image = view.pivot_image_px.value_or(camera.principal_point_px);
  const cv::Vec3d ray((image.x - camera.principal_point_px.x) / camera.focal_px,
                      (image.y - camera.principal_point_px.y) / camera.focal_px, 1.0);
  const cv::Vec3d t = view.distance_mm * ray - camera_R_paper * cv::Vec3d(pivot.x, pivot.y, 0);
  const cv::Matx33d camera_from_plane(camera_R_paper(0, 0), camera_R_paper(0, 1), t[0],
                                      camera_R_paper(1, 0), camera_R_paper(1, 1), t[1],
                                      camera_R_paper(2, 0), camera_R_paper(2, 1), t[2]);
  return camera.intrinsics() * camera_from_plane;
}

Point2 project(const cv::Matx33d& H, Point2 p) {
  const cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1.0);
  return {q[0] / q[2], q[1] / q[2]};
}

double depth(const cv::Matx33d& H, Point2 p) {
  return H(2, 0) * p.x + H(2, 1) * p.y + H(2, 2);
}

double marker_height_px(const cv::Matx33d& H, const markers::PlacedMarker& marker) {
  const Point2 top = project(H, {marker.center_mm.x, marker.origin_mm.y});
  const Point2 bottom = project(H, {marker.center_mm.x, marker.origin_mm.y + marker.height_mm});
  return std::hypot(bottom.x - top.x, bottom.y - top.y);
}

double min_marker_height_px(const cv::Matx33d& H, const markers::SheetLayout& layout) {
  double smallest = std::numeric_limits<double>::infinity();
  for (const auto& m : layout.markers())
    smallest = std::min(smallest, marker_height_px(H, m));
  return smallest;
}

bool paper_in_image(const cv::Matx33d& H, const markers::SheetSpec& sheet, cv::Size image_size,
                    double margin_px) {
  // The image of a convex region entirely in front of the camera is the convex hull of the
  // images of its corners.
  for (const Point2 corner : {Point2{0, 0}, Point2{sheet.width_mm, 0},
                              Point2{sheet.width_mm, sheet.height_mm}, Point2{0, sheet.height_mm}})
    if (depth(H, corner) <= 0 || !inside(project(H, corner), image_size, margin_px)) return false;
  return true;
}

SheetView with_min_marker_height(const PinholeCamera& camera, SheetView view,
                                 const markers::SheetLayout& layout, double height_px) {
  if (!(height_px > 0)) throw std::invalid_argument("with_min_marker_height: height must be > 0");
  const auto min_height = [&](double distance_mm) {
    view.distance_mm = distance_mm;
    const cv::Matx33d H = homography_for_view(camera, view, layout.spec());
    for (const Point2 c : {Point2{0, 0}, Point2{layout.spec().width_mm, 0},
                           Point2{layout.spec().width_mm, layout.spec().height_mm},
                           Point2{0, layout.spec().height_mm}})
      if (depth(H, c) <= 0) return -1.0;  // part of the sheet behind the camera
    return min_marker_height_px(H, layout);
  };
  // Heights fall as the sheet recedes, but not monotonically everywhere under a steep tilt: find
  // the farthest distance that shows the markers this tall, bracketing it from far away.
  const double size_mm = std::hypot(layout.spec().width_mm, layout.spec().height_mm);
  double far = size_mm;
  while (min_height(far) >= height_px)
    far *= 2;
  double near = far;
  while (min_height(near) < height_px) {
    near *= 0.95;
    if (near < 1e-3 * size_mm)
      throw std::invalid_argument(
          "with_min_marker_height: no distance shows the markers that tall");
  }
  far = near / 0.95;
  for (int step = 0; step < 200 && far - near > 1e-12 * far; ++step) {
    const double mid = 0.5 * (near + far);
    (min_height(mid) >= height_px ? near : far) = mid;
  }
  view.distance_mm = 0.5 * (near + far);
  return view;
}

std::vector<PlanarMarkerTruth> ground_truth(const markers::SheetLayout& layout, const cv::Matx33d& H,
                                      cv::Size image_size) {
  std::vector<PlanarMarkerTruth> truth;
  truth.reserve(layout.markers().size());
  for (const auto& m : layout.markers()) {
    PlanarMarkerTruth t;
    t.id = m.id;
    t.center_px = project(H, m.center_mm);
    t.height_px = marker_height_px(H, m);
    t.in_image = true;
    const double x0 = m.origin_mm.x, y0 = m.origin_mm.y;
    for (const Point2 corner :
         {Point2{x0, y0}, Point2{x0 + m.width_mm, y0}, Point2{x0 + m.width_mm, y0 + m.height_mm},
          Point2{x0, y0 + m.height_mm}})
      t.in_image = t.in_image && depth(H, corner) > 0 && inside(project(H, corner), image_size, 0);
    for (const auto& d : m.dots)
      t.dots.push_back({d.bar, d.index, project(H, d.center_mm)});
    truth.push_back(std::move(t));
  }
  return truth;
}

}  // namespace papertrack::sim
