#include "papertrack/markers/sheet_artwork.hpp"

namespace papertrack::markers {
namespace {

Rect2 paper_rect_mm(const PlacedMarker& m, const Rect2& local_units) {
  const Point2 a = m.to_paper_mm({local_units.x0, local_units.y0});
  const Point2 b = m.to_paper_mm({local_units.x1, local_units.y1});
  return {a.x, a.y, b.x, b.y};
}

Rect2 view_rect_mm(const SheetSpec& spec, Face face, const Rect2& paper) {
  if (face == Face::kFront) return paper;
  return {spec.width_mm - paper.x1, paper.y0, spec.width_mm - paper.x0, paper.y1};
}

}  // namespace

Point2 view_from_paper_mm(const SheetSpec& spec, Face face, Point2 paper_mm) {
  if (face == Face::kFront) return paper_mm;
  return {spec.width_mm - paper_mm.x, paper_mm.y};
}

FaceArtwork face_artwork(const SheetLayout& layout, Face face) {
  const SheetSpec& spec = layout.spec();
  const bool front = face == Face::kFront;
  FaceArtwork art;
  art.face = face;
  art.width_mm = spec.width_mm;
  art.height_mm = spec.height_mm;
  art.background_dark = !front;  // white paper on the front, black surround on the back

  const auto add = [&](const PlacedMarker& m, const Rect2& local_units, bool dark_on_front) {
    art.rects.push_back(
        {view_rect_mm(spec, face, paper_rect_mm(m, local_units)), dark_on_front == front});
  };
  for (const PlacedMarker& m : layout.markers())
    add(m, {0.0, 0.0, kMarkerWidthUnits, kMarkerHeightUnits}, /*dark_on_front=*/true);  // A
  for (const PlacedMarker& m : layout.markers())
    for (int bar = 0; bar < kBarCount; ++bar)
      add(m, bar_rect_units(bar), false);  // B
  for (const PlacedMarker& m : layout.markers())
    for (const DotPlacement& d : dot_placements(m.code)) {  // C
      const double half = kDotSizeUnits / 2;
      add(m,
          {d.center_units.x - half, d.center_units.y - half, d.center_units.x + half,
           d.center_units.y + half},
          true);
    }
  return art;
}

}  // namespace papertrack::markers
