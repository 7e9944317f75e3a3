#pragma once
// Library papertrack::dds_detections: one frame's detections (vision::DetectedMarker) as a
// Paper2D, and back (for programs that draw or re-publish them; the modeller converts a Paper2D
// straight to the tracker's estimation::MarkerPixels, convert_observations.hpp).

#include <span>
#include <vector>

#include "papertrack/dds/paper2d.hpp"
#include "papertrack/dds/sample.hpp"
#include "papertrack/vision/marker_detector.hpp"

namespace papertrack::dds {

/// One frame's detections. Markers beyond the bound (kMaxMarkers: more than a sheet has, so
/// only spurious ones) are left out, lowest quality first. Throws std::length_error for a
/// camera id longer than 63 characters.
Owned<Paper2DMsg> to_paper2d(const Paper2DHeader& header,
                             std::span<const vision::DetectedMarker> markers);
/// The detections (code from the id, dots up to kMaxDotsPerMarker). Validate first
/// (paper2d.hpp): this converts whatever it is given.
std::vector<vision::DetectedMarker> to_detected_markers(const Paper2DMsg& message);

}  // namespace papertrack::dds
