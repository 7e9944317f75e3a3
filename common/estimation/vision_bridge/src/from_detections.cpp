#include "papertrack/estimation/from_detections.hpp"

#include <algorithm>

namespace papertrack::estimation {

MarkerPixels pixels_from_detection(std::size_t camera_index, const vision::DetectedMarker& marker) {
  MarkerPixels out;
  out.camera_index = camera_index;
  out.marker_id = marker.id;
  const auto dots = marker.dots();
  const std::size_t count = std::min<std::size_t>(dots.size(), vision::kMaxDotsPerMarker);
  out.dots.reserve(count);
  for (std::size_t i = 0; i < count; ++i)
    out.dots.push_back({dots[i].bar, dots[i].index, {dots[i].center_px.x, dots[i].center_px.y}});
  return out;
}

std::vector<MarkerPixels> pixels_from_detections(std::size_t camera_index,
                                                 std::span<const vision::DetectedMarker> markers) {
  std::vector<MarkerPixels> out;
  out.reserve(markers.size());
  for (const vision::DetectedMarker& marker : markers)
    out.push_back(pixels_from_detection(camera_index, marker));
  return out;
}

}  // namespace papertrack::estimation
