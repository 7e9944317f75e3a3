#include "papertrack/dds/convert_observations.hpp"

#include <algorithm>
#include <array>

#include "papertrack/dds/sample.hpp"

namespace papertrack::dds {

std::vector<estimation::MarkerObservation> to_observations(const Paper2DMsg& m,
                                                           const markers::SheetLayout& layout,
                                                           std::size_t camera_index) {
  std::vector<estimation::MarkerObservation> out;
  out.reserve(elements(m.markers).size());
  std::array<estimation::DotPixel, kMaxDotsPerMarker> dots;
  for (const auto& o : elements(m.markers)) {
    const std::size_t count = std::min<std::size_t>(o.dot_count, kMaxDotsPerMarker);
    for (std::size_t j = 0; j < count; ++j)
      dots[j] = {
          o.dot_bar[j], o.dot_index[j], {o.dot_center_px[2 * j], o.dot_center_px[2 * j + 1]}};
    if (auto observation = estimation::make_observation(
            layout, camera_index, o.id, std::span<const estimation::DotPixel>(dots.data(), count)))
      out.push_back(std::move(*observation));
  }
  return out;
}

}  // namespace papertrack::dds
