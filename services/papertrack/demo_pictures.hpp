#pragma once
// The pictures `papertrack demo` writes into --out (docs/services/papertrack.md, "demo"):
// the tracking demo's camera mosaic and model beside truth, the pick-up's filmstrip and
// timeline.

#include <filesystem>
#include <string>
#include <vector>

#include "demo_observers.hpp"
#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::demo {

/// The five views of `world` with the detector's findings drawn; returns the markers detected.
int write_camera_mosaic(const sim::WorldState& world, const geometry::CameraRig& rig,
                        sim::MeshRenderer& renderer, const std::filesystem::path& file);

/// Ground truth and the tracked model rendered from one virtual camera, and the model's error
/// per node as a colour map.
void write_model_picture(const sim::WorldState& truth, const models::PaperState& state,
                         const markers::SheetLayout& layout, sim::MeshRenderer& renderer,
                         const std::string& model_name, const std::filesystem::path& file);

/// One tile per state entered: the world at that moment from one camera (the one that saw most
/// markers at most of the entries), its detections and the tracked model's grid drawn, the state
/// and world time written.
/// Returns the tiles drawn (entries without a world are left out).
int write_pickup_filmstrip(const std::vector<StateEntry>& entries, const geometry::CameraRig& rig,
                           sim::MeshRenderer& renderer, const std::filesystem::path& file);

/// The states over world time as coloured bars, one row per state entered, and under them the
/// true sheet's lowest point and the judge's held / not held.
void write_pickup_timeline(const PickupStats& pickup, double min_lowest_m,
                           const std::filesystem::path& file);

}  // namespace papertrack::demo
