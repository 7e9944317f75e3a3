#include "papertrack/estimation/observation.hpp"

namespace papertrack::estimation {

std::optional<MarkerObservation> make_observation(const markers::SheetLayout& layout,
                                                  std::size_t camera_index, int marker_id,
                                                  std::span<const DotPixel> dots) {
  const markers::PlacedMarker* marker = layout.find(marker_id);
  if (marker == nullptr) return std::nullopt;
  MarkerObservation out;
  out.camera_index = camera_index;
  out.marker_id = marker_id;
  out.center_paper_mm = {marker->center_mm.x, marker->center_mm.y};
  out.dots.reserve(dots.size());
  for (const DotPixel& dot : dots) {
    if (!dot.pixel_px.allFinite()) continue;
    for (const markers::PlacedDot& placed : marker->dots) {
      if (placed.bar == dot.bar && placed.index == dot.index) {
        out.dots.push_back(
            {dot.bar, dot.index, {placed.center_mm.x, placed.center_mm.y}, dot.pixel_px});
        break;
      }
    }
  }
  return out;
}

}  // namespace papertrack::estimation
