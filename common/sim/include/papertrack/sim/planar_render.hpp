#pragma once
// Renders a flat printed sheet seen by a camera: the synthetic frames with exact ground truth that
// the marker detector is tested and measured on.
//
// A frame shows a table (one grey level) and on it the paper: white paper, black ink, or the
// inverted colours on the back face. render_planar() integrates the exact area of every pixel
// covered by each printed shape (CoverageRaster), so dot centroids carry no sampling bias; it
// draws any PaperPattern, so that other marker systems can be drawn exactly the same way for
// comparison. render_planar_supersampled() renders the same sheet by point samples of
// SheetLayout::is_dark (the spec's own point query), an independent path used to check the first
// against the spec and the starting point for scenes that are not planar.

#include <opencv2/core.hpp>
#include <vector>

#include "papertrack/markers/marker_geometry.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/planar_view.hpp"
#include "papertrack/sim/supersample.hpp"

namespace papertrack::sim {

using markers::Rect2;

/// Grey levels and frame size.
struct PlanarRenderOptions {
  cv::Size image_size{1280, 960};
  double table_grey = 90.0;  // background around the paper
  double paper_white_grey = 220.0;
  double ink_grey = 30.0;
};

/// One rectangle of a print, in paper mm. `ink` is +1 for a printed rectangle and -1 for a hole
/// cut out of an enclosing one (a marker's bar inside its A); the sum over the rectangles at any
/// point must be 0 (paper) or 1 (ink).
struct InkRect {
  Rect2 rect_mm;
  int ink = 1;
};

/// What is printed on one face of a flat sheet, as seen on the front (paper coordinates).
struct PaperPattern {
  double width_mm = 0;
  double height_mm = 0;
  std::vector<InkRect> rects;
};

/// The front print of a sheet layout: per marker, A (+1), its four bars (-1), its dots (+1).
PaperPattern pattern_of(const markers::SheetLayout& layout);

/// Renders `face` of the pattern under image_H_paper (paper mm -> image px, positive depth for
/// visible points; a homography with negative depth at all four paper corners is taken with the
/// opposite sign). The back face shows the colour-inverted print at the same paper points; the
/// caller's homography decides from which side it is seen (SheetView::face). Returns CV_32FC1
/// grey levels, not rounded (apply image effects to this, then to_grey8()).
cv::Mat render_planar_f32(const PaperPattern& pattern, Face face, const cv::Matx33d& image_H_paper,
                          const PlanarRenderOptions& options = {});

/// render_planar_f32 of the layout's print, rounded to CV_8UC1.
cv::Mat render_planar(const markers::SheetLayout& layout, Face face,
                      const cv::Matx33d& image_H_paper, const PlanarRenderOptions& options = {});

/// The same frame by adaptive supersampling of SheetLayout::is_dark (see supersample.hpp).
/// CV_32FC1; slower and noisier than render_planar_f32, which it serves to check.
cv::Mat render_planar_supersampled(const markers::SheetLayout& layout, Face face,
                                   const cv::Matx33d& image_H_paper,
                                   const PlanarRenderOptions& options = {},
                                   const SupersampleOptions& sampling = {});

}  // namespace papertrack::sim
