#pragma once
// Library papertrack::estimation_vision: the detector's markers as the pixels the estimation
// takes in. The only place that sees both vision and estimation, so that neither depends on the
// other. No layout here: the paper positions are looked up once, where the pixels are used
// (estimation::make_observation, as tracking::PaperTracker does).

#include <cstddef>
#include <span>
#include <vector>

#include "papertrack/estimation/observation.hpp"
#include "papertrack/vision/marker_detector.hpp"

namespace papertrack::estimation {

/// One detected marker's dot identities and pixels, as seen by camera `camera_index` (at most
/// vision::kMaxDotsPerMarker dots).
MarkerPixels pixels_from_detection(std::size_t camera_index, const vision::DetectedMarker& marker);

/// All markers of one image, in the detector's order.
std::vector<MarkerPixels> pixels_from_detections(std::size_t camera_index,
                                                 std::span<const vision::DetectedMarker> markers);

}  // namespace papertrack::estimation
