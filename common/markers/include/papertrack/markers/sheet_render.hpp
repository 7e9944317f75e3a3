#pragma once
// Raster images of a sheet's faces (front.png, back.png), anti-aliased by exact area coverage.
//
// Pixel contract (OpenCV convention, pixel (u, v) is the square [u, u+1) x [v, v+1) around
// centre (u + 0.5, v + 0.5) in image-edge coordinates; s = 25.4 / dpi mm per pixel):
// - front: the centre of pixel (u, v) is paper point ((u + 0.5) s, (v + 0.5) s);
// - back, seen from behind (mirrored, colours inverted): paper point (W - (u + 0.5) s, (v + 0.5)
// s). Grey = 255 (white) minus 255 times the dark fraction of the pixel's area. The image is
// round(W / s) x round(H / s) pixels; a pixel reaching past the paper's edge counts the missing
// part as the face's background colour.

#include <opencv2/core/mat.hpp>

#include "papertrack/markers/sheet_artwork.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace papertrack::markers {

inline constexpr double kDefaultDpi = 300.0;
/// Largest image side rendered, in pixels (an A3 sheet at 2400 dpi is 28063 x 39685).
inline constexpr int kMaxImageSidePx = 65535;

/// round(W / 25.4 * dpi) x round(H / 25.4 * dpi). Throws std::invalid_argument if dpi is not a
/// positive finite number or a side falls outside 1..kMaxImageSidePx.
cv::Size face_image_size(const SheetSpec& spec, double dpi);

/// Continuous pixel coordinates (centre of pixel (0,0) at (0,0)) of a paper point on `face`'s
/// image, and the inverse.
Point2 pixel_from_paper_mm(const SheetSpec& spec, Face face, double dpi, Point2 paper_mm);
Point2 paper_mm_from_pixel(const SheetSpec& spec, Face face, double dpi, Point2 pixel);

/// Draws an artwork as an 8-bit grey image (CV_8UC1) at `dpi`: exact area coverage of every
/// rectangle, computed separably per rectangle (coverage of a pixel = x overlap * y overlap).
cv::Mat render_artwork(const FaceArtwork& art, double dpi = kDefaultDpi);

/// render_artwork(face_artwork(layout, face), dpi).
cv::Mat render_face(const SheetLayout& layout, Face face, double dpi = kDefaultDpi);

}  // namespace papertrack::markers
