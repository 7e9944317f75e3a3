#pragma once
// Library papertrack::dds_observations: a received Paper2D straight to the observations the
// estimation consumes (no detour through the detector's types).

#include <cstddef>
#include <vector>

#include "papertrack/dds/topics.hpp"
#include "papertrack/estimation/observation.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace papertrack::dds {

/// The markers of one Paper2D as observations of camera `camera_index`, paper positions from
/// `layout` (estimation::make_observation: ids the layout lacks, dots the marker lacks and
/// non-finite pixels are left out). Validate first (paper2d.hpp).
std::vector<estimation::MarkerObservation> to_observations(const Paper2DMsg& message,
                                                           const markers::SheetLayout& layout,
                                                           std::size_t camera_index);

}  // namespace papertrack::dds
