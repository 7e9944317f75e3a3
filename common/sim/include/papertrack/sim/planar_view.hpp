#pragma once
// Planar views of a sheet: a pinhole camera looking at the flat sheet, the homography
// image_H_paper it induces, and the ground truth of where every marker and dot appears.
//
// image_H_paper maps paper millimetres (markers.md: origin at the front face's top-left corner,
// x right, y down) to image pixels (OpenCV: centre of the top-left pixel is (0, 0)). Its third
// homogeneous coordinate is the depth of the paper point in front of the camera, so it is
// positive for every visible point; homographies built here follow that convention.

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "papertrack/markers/marker_geometry.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace papertrack::sim {

using markers::Face;
using markers::Point2;

/// An ideal pinhole camera (no distortion, square pixels).
struct PinholeCamera {
  cv::Size image_size{1280, 960};
  double focal_px = 1100.0;
  Point2 principal_point_px{639.5, 479.5};

  /// The 3x3 intrinsic matrix K.
  cv::Matx33d intrinsics() const;
};

/// Where the sheet is, relative to the camera (camera frame: x right, y down, z forward).
///
/// Starting from the fronto-parallel pose (paper x along image x, paper y along image y, the
/// pivot at depth `distance_mm` on the ray through `pivot_image_px`), the sheet is, in this
/// order: turned by 180
/// degrees about the vertical line through the pivot if `face` is the back (a long-edge flip, so
/// the back faces the camera and looks like the mirror image of the front);
/// rotated by `in_plane_deg` about the optical axis (positive turns image x towards image y,
/// i.e. clockwise on screen); tilted by `tilt_deg` about the axis through the pivot that lies in
/// the image plane at direction `tilt_axis_deg` from image x (right-handed: with the axis along
/// image x, a positive tilt brings the upper half of the sheet nearer the camera).
struct SheetView {
  Face face = Face::kFront;
  double in_plane_deg = 0.0;
  double tilt_deg = 0.0;
  double tilt_axis_deg = 0.0;
  double distance_mm = 600.0;  // depth (camera z) of the pivot
  /// Paper point the pose turns about; the sheet's centre when empty.
  std::optional<Point2> pivot_mm;
  /// Where the pivot appears in the image; the principal point (on the optical axis) when empty.
  std::optional<Point2> pivot_image_px;
};

/// image_H_paper of the sheet seen by the camera.
cv::Matx33d homography_for_view(const PinholeCamera& camera, const SheetView& view,
                                const markers::SheetSpec& sheet);

/// The image point of a paper point (projective division; meaningful where depth() > 0).
Point2 project(const cv::Matx33d& image_H_paper, Point2 paper_mm);
/// The third homogeneous coordinate of a paper point: its depth, positive in front of the camera.
double depth(const cv::Matx33d& image_H_paper, Point2 paper_mm);

/// Projected length, in pixels, of the marker's vertical centre line (top edge to bottom edge).
double marker_height_px(const cv::Matx33d& image_H_paper, const markers::PlacedMarker& marker);
/// The smallest marker_height_px over the layout.
double min_marker_height_px(const cv::Matx33d& image_H_paper, const markers::SheetLayout& layout);

/// True when the whole paper lies in front of the camera and at least `margin_px` inside the
/// image's pixel centres.
bool paper_in_image(const cv::Matx33d& image_H_paper, const markers::SheetSpec& sheet,
                    cv::Size image_size, double margin_px = 0.0);

/// `view` with its distance changed so that the smallest marker appears `height_px` tall.
/// Throws std::invalid_argument when the height is not positive or no distance achieves it.
SheetView with_min_marker_height(const PinholeCamera& camera, SheetView view,
                                 const markers::SheetLayout& layout, double height_px);

/// Ground truth of one marker in an image: projections of the paper points the marker spec
/// defines. The dots are the same paper points on both faces (markers.md), so this does not
/// depend on the face shown.
struct PlanarDotTruth {
  int bar = 0;
  int index = 0;
  Point2 center_px;
};
struct PlanarMarkerTruth {
  int id = 0;
  Point2 center_px;  // projection of the marker's centre (not the centroid of its image)
  double height_px = 0;
  bool in_image = false;  // all of A in front of the camera and inside the pixel-centre rectangle
  std::vector<PlanarDotTruth> dots;
};

/// Ground truth of every marker of the layout, in layout order.
std::vector<PlanarMarkerTruth> ground_truth(const markers::SheetLayout& layout,
                                      const cv::Matx33d& image_H_paper, cv::Size image_size);

}  // namespace papertrack::sim
