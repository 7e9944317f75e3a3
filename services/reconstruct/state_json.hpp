#pragma once
// A paper model's state as the JSON contract of docs/services/reconstruct.md:
// world frame of the rig, metres, rotation matrices row-major.

#include <nlohmann/json.hpp>

#include "papertrack/models/paper_model.hpp"

namespace papertrack::reconstruct {

/// {"markers":[{"id","seen","pose":{"R":[9],"t_m":[3]},"center_m":[3]}],
///  "surface":{"grid":[cols,rows],"nodes_m":[[x,y,z]...],"paper_mm":[[x,y]...],
///             "support":["data"|"interpolated"|"extrapolated"...],"uncertainty_mm":[...]},
///  "frame":{"R":[9],"t_m":[3]},"face_up":"front"|"back","stale":bool}
/// support and uncertainty_mm per node from models::node_confidence (null when infinite: no
/// marker seen).
nlohmann::json state_to_json(const models::PaperState& state, const markers::SheetLayout& layout);

}  // namespace papertrack::reconstruct
