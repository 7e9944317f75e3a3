#include "papertrack/estimation/from_detections.hpp"

#include <array>

namespace papertrack::estimation {

std::optional<MarkerObservation> observation_from_detection(const markers::SheetLayout& layout,
                                                            std::size_t camera_index,
                                                            const vision::DetectedMarker& marker) {
  std::array<DotPixel, vision::kMaxDotsPerMarker> dots;
  std::size_t count = 0;
  for (const vision::DetectedDot& dot : marker.dots()) {
    if (count == dots.size()) break;
    dots[count++] = {dot.bar, dot.index, {dot.center_px.x, dot.center_px.y}};
  }
  return make_observation(layout, camera_index, marker.id,
                          std::span<const DotPixel>(dots.data(), count));
}

std::vector<MarkerObservation> observations_from_detections(
    const markers::SheetLayout& layout, std::size_t camera_index,
    std::span<const vision::DetectedMarker> markers) {
  std::vector<MarkerObservation> out;
  out.reserve(markers.size());
  for (const vision::DetectedMarker& marker : markers) {
    if (std::optional<MarkerObservation> obs =
            observation_from_detection(layout, camera_index, marker)) {
      out.push_back(std::move(*obs));
    }
  }
  return out;
}

}  // namespace papertrack::estimation
