#include "papertrack/dds/convert_detections.hpp"

#include <algorithm>
#include <numeric>

#include "papertrack/dds/convert_values.hpp"
#include "papertrack/markers/codes.hpp"

namespace papertrack::dds {

Owned<Paper2DMsg> to_paper2d(const Paper2DHeader& header,
                             std::span<const vision::DetectedMarker> markers) {
  Owned<Paper2DMsg> m;
  assign(m->camera_id, header.camera_id);
  m->frame_number = header.frame_number;
  m->capture_time_ns = header.capture_time_ns;
  m->width_px = static_cast<std::uint32_t>(std::max(0, header.width_px));
  m->height_px = static_cast<std::uint32_t>(std::max(0, header.height_px));
  m->detect_duration_ms = static_cast<float>(header.detect_duration_ms);

  std::vector<std::size_t> order(markers.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (order.size() > kMaxMarkers) {
    // Keep the best: stable, so equal qualities keep the detector's order.
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return markers[a].quality > markers[b].quality;
    });
    order.resize(kMaxMarkers);
    std::sort(order.begin(), order.end());
  }
  auto out = resize(m->markers, order.size(), kMaxMarkers);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto& d = markers[order[k]];
    auto& o = out[k];
    o.id = static_cast<std::uint16_t>(d.id);
    o.face = to_msg(d.face);
    o.quality = static_cast<float>(d.quality);
    o.center_px[0] = d.center_px.x;
    o.center_px[1] = d.center_px.y;
    for (int b = 0; b < markers::kBarCount; ++b) {
      o.bars_px[2 * b] = d.bars_px[b].x;
      o.bars_px[2 * b + 1] = d.bars_px[b].y;
    }
    const auto dots = d.dots();
    const std::size_t n = std::min(dots.size(), kMaxDotsPerMarker);
    o.dot_count = static_cast<std::uint8_t>(n);
    for (std::size_t j = 0; j < n; ++j) {
      o.dot_bar[j] = static_cast<std::uint8_t>(dots[j].bar);
      o.dot_index[j] = static_cast<std::uint8_t>(dots[j].index);
      o.dot_center_px[2 * j] = dots[j].center_px.x;
      o.dot_center_px[2 * j + 1] = dots[j].center_px.y;
    }
  }
  return m;
}

std::vector<vision::DetectedMarker> to_detected_markers(const Paper2DMsg& m) {
  std::vector<vision::DetectedMarker> result;
  for (const auto& o : elements(m.markers)) {
    vision::DetectedMarker d;
    d.id = o.id;
    d.code = markers::code_of_id(std::min<int>(o.id, markers::kIdCount - 1));
    d.face = from_msg(o.face);
    d.quality = o.quality;
    d.center_px = {o.center_px[0], o.center_px[1]};
    for (int b = 0; b < markers::kBarCount; ++b)
      d.bars_px[b] = {o.bars_px[2 * b], o.bars_px[2 * b + 1]};
    d.dot_count = std::min<int>(o.dot_count, static_cast<int>(kMaxDotsPerMarker));
    for (int j = 0; j < d.dot_count; ++j) {
      d.dot_storage[j].bar = o.dot_bar[j];
      d.dot_storage[j].index = o.dot_index[j];
      d.dot_storage[j].center_px = {o.dot_center_px[2 * j], o.dot_center_px[2 * j + 1]};
    }
    result.push_back(d);
  }
  return result;
}

}  // namespace papertrack::dds
