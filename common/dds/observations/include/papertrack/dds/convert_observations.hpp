#pragma once
// Library papertrack::dds_observations: a received Paper2D straight to the marker pixels the
// tracker takes in (no detour through the detector's types, and no layout: the tracker looks the
// paper positions up once).

#include <cstddef>
#include <vector>

#include "papertrack/dds/topics.hpp"
#include "papertrack/estimation/observation.hpp"

namespace papertrack::dds {

/// The markers of one Paper2D as the dot identities and pixels of camera `camera_index`, in the
/// message's order (at most kMaxDotsPerMarker dots each). Validate first (paper2d.hpp).
std::vector<estimation::MarkerPixels> to_marker_pixels(const Paper2DMsg& message,
                                                       std::size_t camera_index);

}  // namespace papertrack::dds
