#pragma once
// CoverageRaster: exact anti-aliasing of straight-edged shapes by area coverage.
//
// Every pixel receives the exact fraction of its area that a polygon covers (a box filter, the
// model of a camera pixel with a 100 % fill factor), so shapes drawn with it carry no sampling
// noise and no bias: what the renderer draws is what the ground truth says, to float precision.
//
// Method: each edge deposits, in the cells it crosses, its signed height times the share of the
// cell to its right; a running sum along every row then yields the covered area. Coverage is
// linear in the shapes, so nested shapes (a marker's A minus its bars plus its dots) are drawn in
// one pass by adding polygons with positive and negative weights.
//
// Pixel coordinates follow OpenCV: pixel (x, y) is the square [x - 0.5, x + 0.5) x
// [y - 0.5, y + 0.5).

#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "papertrack/markers/marker_geometry.hpp"

namespace papertrack::sim {

using markers::Point2;

class CoverageRaster {
 public:
  /// An empty raster for images of this size (one float per pixel).
  explicit CoverageRaster(cv::Size size);

  cv::Size size() const { return size_; }

  /// Adds weight x (area of the pixel covered by the simple polygon) to every pixel. Vertices in
  /// pixel coordinates, either orientation, implicitly closed. Parts outside the image are
  /// clipped; vertices must be finite.
  void add_polygon(std::span<const Point2> vertices_px, double weight);

  /// Writes base + the weighted coverage sum into `out` (resized to CV_32FC1 of this size).
  void resolve(cv::Mat& out, float base) const;
  /// As resolve(), clamping the sum to [0, 1]: the coverage of the union of all polygons added
  /// with weight 1 (exact where their edges do not share a pixel).
  void resolve_union(cv::Mat& out) const;
  /// As resolve(), but integrates in place and hands over the buffer (no second image-sized
  /// allocation); the raster is empty afterwards.
  cv::Mat take_resolved(float base);

  /// Forgets every polygon.
  void clear();

 private:
  void add_edge(Point2 a, Point2 b, double weight);
  void add_row_piece(int row, double xa, double xb, double height);
  void add_clipped_piece(int row, double xa, double xb, double height);
  float* row_cells(int row);

  cv::Size size_;
  // Row y holds the deposits of pixel row y: pixel x is the running sum of cells 0..x. Deposits
  // beyond the last column affect no pixel and are dropped.
  cv::Mat cells_;  // CV_32FC1, allocated on first use
};

}  // namespace papertrack::sim
