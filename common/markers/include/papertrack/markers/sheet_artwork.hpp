#pragma once
// What a face of a sheet looks like to someone looking at it, as a painter's list of axis-aligned
// rectangles: the one description of the printed artwork that every output (PNG, PDF) draws, so
// that the outputs cannot disagree with each other.

#include <vector>

#include "papertrack/markers/marker_geometry.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace papertrack::markers {

/// One filled rectangle in view millimetres (see FaceArtwork), dark (ink) or light (paper colour).
struct ArtworkRect {
  Rect2 rect_mm;
  bool dark = false;
};

/// A face as seen by whoever looks at it: the front from the front, the back from behind (mirrored
/// left-right, colours inverted; markers.md "Front and back faces").
///
/// View millimetres: origin at the viewer's top-left corner of the sheet, x right, y down. On the
/// front they are paper coordinates; on the back view x = width_mm - paper x, view y = paper y.
///
/// Paint `background_dark` over the whole sheet, then `rects` in order, each over the earlier
/// ones. Order: every A, then every B, then every C. The rectangles nest: each lies inside exactly
/// one rectangle of the previous kind (or the background), whose colour is the opposite of its
/// own, and rectangles of one kind are disjoint. So the darkness of any area is the signed sum
/// background + sum(+-area) (+ for dark, - for light), which is what makes exact anti-aliasing
/// by area coverage a simple sum.
struct FaceArtwork {
  Face face = Face::kFront;
  double width_mm = 0;
  double height_mm = 0;
  bool background_dark = false;
  std::vector<ArtworkRect> rects;
};

FaceArtwork face_artwork(const SheetLayout& layout, Face face);

/// Paper point -> view point of `face` (and back: the mapping is its own inverse).
Point2 view_from_paper_mm(const SheetSpec& spec, Face face, Point2 paper_mm);
inline Point2 paper_from_view_mm(const SheetSpec& spec, Face face, Point2 view_mm) {
  return view_from_paper_mm(spec, face, view_mm);
}

}  // namespace papertrack::markers
