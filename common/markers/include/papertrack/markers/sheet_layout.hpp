#pragma once
// Where the markers sit on a sheet, in paper coordinates (markers.md, "The standard sheet"):
// millimetres, origin at the top-left corner of the front face, x right along the short edge,
// y down, z = x cross y out of the back face.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "papertrack/markers/codes.hpp"
#include "papertrack/markers/marker_geometry.hpp"

namespace papertrack::markers {

enum class Face { kFront, kBack };
std::string_view to_string(Face face);

/// What to lay out: paper size and marker grid.
struct SheetSpec {
  double width_mm = 210.0;   // A4
  double height_mm = 297.0;  // A4
  int cols = 5;
  int rows = 6;
};

/// Parses "a4", "a3", "letter" or "WxH" in mm (e.g. "200x250"); nothing on a malformed name.
std::optional<SheetSpec> paper_from_name(std::string_view name, SheetSpec base = {});
/// Parses "CxR" (e.g. "5x6") into the grid of `base`; nothing on a malformed grid.
std::optional<SheetSpec> grid_from_name(std::string_view name, SheetSpec base = {});

struct PlacedDot {
  int bar = 0;
  int index = 0;
  Point2 center_mm;
};

struct PlacedMarker {
  int id = 0;
  MarkerCode code;
  int col = 0, row = 0;
  Point2 origin_mm;  // top-left corner of A on the front face
  Point2 center_mm;
  double width_mm = 0, height_mm = 0;
  std::vector<PlacedDot> dots;

  /// Paper point of a marker-local point (front-face units).
  Point2 to_paper_mm(Point2 local_units) const;
};

/// A sheet's marker layout. Markers are in row-major order (row 0 at the top).
class SheetLayout {
 public:
  /// Lays out `spec`: square units as large as fit with gaps of >= 1.5 units between markers and
  /// to the edges (rounded down to 0.1 mm), gaps spread evenly; codes from
  /// valid_codes_by_preference(). Throws std::invalid_argument if the grid has more cells than
  /// there are codes, or the paper is too small.
  static SheetLayout make(const SheetSpec& spec);

  const SheetSpec& spec() const { return spec_; }
  double unit_mm() const { return unit_mm_; }
  const std::vector<PlacedMarker>& markers() const { return markers_; }
  /// The marker with this id, or nullptr.
  const PlacedMarker* find(int id) const;

  /// True where the face is dark (ink on the front, bare paper on the inverted back) at this paper
  /// point. O(1): the point query of every renderer.
  bool is_dark(Face face, Point2 paper_mm) const;

  /// layout.json (issue contract): {"paper_mm":[w,h],"grid":[c,r],"markers":[...]}.
  std::string to_json() const;
  /// Reads layout.json as written by to_json(); throws std::runtime_error with a reason.
  static SheetLayout from_json(std::string_view text);
  /// Reads a layout.json file; throws std::runtime_error "FILE: reason" (cannot be read, or what
  /// from_json says).
  static SheetLayout read_file(const std::filesystem::path& file);

 private:
  SheetSpec spec_;
  double unit_mm_ = 0;
  Point2 first_origin_mm_;  // origin of the marker at col 0, row 0
  Point2 pitch_mm_;
  std::vector<PlacedMarker> markers_;
};

}  // namespace papertrack::markers
