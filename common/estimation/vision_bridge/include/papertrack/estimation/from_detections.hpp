#pragma once
// Library papertrack::estimation_vision: the detector's markers as estimation observations. The
// only place that sees both vision and estimation, so that neither depends on the other.

#include <cstddef>
#include <span>
#include <vector>

#include "papertrack/estimation/observation.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/vision/marker_detector.hpp"

namespace papertrack::estimation {

/// One detected marker as an observation of camera `camera_index`; nothing when the layout has no
/// marker with its id. Paper positions come from the layout by dot identity (bar, index), which
/// names the same paper point on both faces.
std::optional<MarkerObservation> observation_from_detection(const markers::SheetLayout& layout,
                                                            std::size_t camera_index,
                                                            const vision::DetectedMarker& marker);

/// All markers of one image (ids the layout does not know are left out).
std::vector<MarkerObservation> observations_from_detections(
    const markers::SheetLayout& layout, std::size_t camera_index,
    std::span<const vision::DetectedMarker> markers);

}  // namespace papertrack::estimation
