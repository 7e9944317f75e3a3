#include "papertrack/dds/convert_observations.hpp"

#include <algorithm>

#include "papertrack/dds/sample.hpp"

namespace papertrack::dds {

std::vector<estimation::MarkerPixels> to_marker_pixels(const Paper2DMsg& m,
                                                       std::size_t camera_index) {
  std::vector<estimation::MarkerPixels> out;
  out.reserve(elements(m.markers).size());
  for (const auto& o : elements(m.markers)) {
    estimation::MarkerPixels& marker = out.emplace_back();
    marker.camera_index = camera_index;
    marker.marker_id = o.id;
    const std::size_t count = std::min<std::size_t>(o.dot_count, kMaxDotsPerMarker);
    marker.dots.reserve(count);
    for (std::size_t j = 0; j < count; ++j)
      marker.dots.push_back(
          {o.dot_bar[j], o.dot_index[j], {o.dot_center_px[2 * j], o.dot_center_px[2 * j + 1]}});
  }
  return out;
}

}  // namespace papertrack::dds
