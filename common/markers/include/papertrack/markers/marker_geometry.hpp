#pragma once
// Geometry of one marker in marker-local units (markers.md, "Geometry").
//
// A marker is 13 x 17 units; origin at its top-left corner as seen on the face where it is
// printed, x right, y down. A fills the rectangle, bar B_i is x in [1,12], y in [4i+1, 4i+4], and
// dot C_ij is a 1 x 1 unit square centred on the bar's axis y = 4i + 2.5.

#include <array>
#include <vector>

#include "papertrack/markers/codes.hpp"

namespace papertrack::markers {

inline constexpr double kMarkerWidthUnits = 13.0;
inline constexpr double kMarkerHeightUnits = 17.0;
inline constexpr double kBarWidthUnits = 11.0;
inline constexpr double kBarHeightUnits = 3.0;
inline constexpr double kDotSizeUnits = 1.0;

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

/// Axis-aligned rectangle [x0, x1) x [y0, y1).
struct Rect2 {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  Point2 center() const { return {(x0 + x1) / 2, (y0 + y1) / 2}; }
};

/// The marker's own centre, (6.5, 8.5) units.
inline constexpr Point2 marker_center_units() {
  return {kMarkerWidthUnits / 2, kMarkerHeightUnits / 2};
}

/// Bar B_i (i = 0..3, top to bottom).
inline constexpr Rect2 bar_rect_units(int bar) {
  return {1.0, 4.0 * bar + 1.0, 12.0, 4.0 * bar + 4.0};
}

/// Centre of bar B_i: (6.5, 4i + 2.5).
inline constexpr Point2 bar_center_units(int bar) {
  return {6.5, 4.0 * bar + 2.5};
}

/// Left x of dot j (0-based) in a bar carrying `dot_count` dots (1..5); markers.md's table.
double dot_left_units(int dot_count, int index);

/// Centre of dot C_ij in a bar carrying `dot_count` dots.
inline Point2 dot_center_units(int bar, int dot_count, int index) {
  return {dot_left_units(dot_count, index) + kDotSizeUnits / 2, 4.0 * bar + 2.5};
}

/// Identity and local position of one dot of a marker.
struct DotPlacement {
  int bar = 0;    // i, 0..3 top to bottom
  int index = 0;  // j, 0..n_i-1 left to right on the printed face
  Point2 center_units;
};

/// All dots of a marker with this code, bar by bar, left to right.
std::vector<DotPlacement> dot_placements(const MarkerCode& code);

}  // namespace papertrack::markers
