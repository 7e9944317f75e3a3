#include "detection_json.hpp"

namespace papertrack::detect {

namespace {
nlohmann::json point(markers::Point2 p) {
  return nlohmann::json::array({p.x, p.y});
}
}  // namespace

nlohmann::json marker_json(const vision::DetectedMarker& m) {
  nlohmann::json bars = nlohmann::json::array(), dots = nlohmann::json::array();
  for (const auto& b : m.bars_px)
    bars.push_back(point(b));
  for (const auto& d : m.dots())
    dots.push_back({{"bar", d.bar}, {"index", d.index}, {"center", point(d.center_px)}});
  return {{"id", m.id},
          {"code", m.code.counts},
          {"face", std::string(markers::to_string(m.face))},
          {"center", point(m.center_px)},
          {"bars", bars},
          {"dots", dots},
          {"quality", m.quality}};
}

nlohmann::json timing_json(const vision::StageTimes& t) {
  return {{"total", t.total_ms},
          {"threshold", t.threshold_ms},
          {"median", t.median_ms},
          {"regions", t.regions_ms},
          {"identify", t.identify_ms}};
}

}  // namespace papertrack::detect
