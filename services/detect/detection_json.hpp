#pragma once
// The JSON document of `papertrack-detect --json` (docs/services/detect.md).

#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "papertrack/vision/marker_detector.hpp"

namespace papertrack::detect {

/// {"id":..,"code":[..],"face":..,"center":[x,y],"bars":[[x,y]x4],"dots":[..],"quality":..}
nlohmann::json marker_json(const vision::DetectedMarker& marker);

/// {"total":..,"threshold":..,"median":..,"regions":..,"identify":..} in milliseconds.
nlohmann::json timing_json(const vision::StageTimes& times);

}  // namespace papertrack::detect
