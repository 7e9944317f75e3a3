#include "papertrack/estimation/observation.hpp"

#include <utility>

namespace papertrack::estimation {

std::optional<MarkerObservation> make_observation(const markers::SheetLayout& layout,
                                                  const MarkerPixels& marker) {
  const markers::PlacedMarker* placed_marker = layout.find(marker.marker_id);
  if (placed_marker == nullptr) return std::nullopt;
  MarkerObservation out;
  out.camera_index = marker.camera_index;
  out.marker_id = marker.marker_id;
  out.center_paper_mm = {placed_marker->center_mm.x, placed_marker->center_mm.y};
  out.dots.reserve(marker.dots.size());
  for (const DotPixel& dot : marker.dots) {
    if (!dot.pixel_px.allFinite()) continue;
    for (const markers::PlacedDot& placed : placed_marker->dots) {
      if (placed.bar == dot.bar && placed.index == dot.index) {
        out.dots.push_back(
            {dot.bar, dot.index, {placed.center_mm.x, placed.center_mm.y}, dot.pixel_px});
        break;
      }
    }
  }
  return out;
}

std::vector<MarkerObservation> make_observations(const markers::SheetLayout& layout,
                                                 std::span<const MarkerPixels> markers) {
  std::vector<MarkerObservation> out;
  out.reserve(markers.size());
  for (const MarkerPixels& marker : markers) {
    if (std::optional<MarkerObservation> observation = make_observation(layout, marker))
      out.push_back(std::move(*observation));
  }
  return out;
}

}  // namespace papertrack::estimation
