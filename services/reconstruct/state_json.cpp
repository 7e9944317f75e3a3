#include "state_json.hpp"

#include <cmath>

#include "papertrack/models/node_confidence.hpp"

namespace papertrack::reconstruct {
namespace {

using nlohmann::json;

json pose_json(const models::Pose3& pose) {
  json r = json::array();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r.push_back(pose.linear()(i, j));
  const auto& t = pose.translation();
  return {{"R", r}, {"t_m", {t.x(), t.y(), t.z()}}};
}

}  // namespace

json state_to_json(const models::PaperState& state, const markers::SheetLayout& layout) {
  json markers = json::array();
  for (const auto& m : state.markers) {
    const auto& c = m.world_T_marker.translation();
    markers.push_back({{"id", m.id},
                       {"seen", m.seen},
                       {"pose", pose_json(m.world_T_marker)},
                       {"center_m", {c.x(), c.y(), c.z()}}});
  }
  json nodes = json::array(), paper = json::array();
  for (const auto& x : state.surface.nodes_m)
    nodes.push_back({x.x(), x.y(), x.z()});
  for (const auto& p : state.surface.paper_mm)
    paper.push_back({p.x(), p.y()});
  json support = json::array(), uncertainty = json::array();
  for (const auto& c : models::node_confidence(state, layout)) {
    support.push_back(std::string(models::to_string(c.support)));
    uncertainty.push_back(std::isfinite(c.uncertainty_mm) ? json(c.uncertainty_mm) : json());
  }
  return {{"markers", markers},
          {"surface",
           {{"grid", {state.surface.cols, state.surface.rows}},
            {"nodes_m", nodes},
            {"paper_mm", paper},
            {"support", support},
            {"uncertainty_mm", uncertainty}}},
          {"frame", pose_json(state.world_T_sheet)},
          {"face_up", std::string(markers::to_string(state.face_up))},
          {"stale", state.stale},
          {"model", std::string(models::to_string(state.kind))},
          {"residual_rms_m", state.residual_rms_m},
          {"update_ms", state.update_duration_s * 1e3}};
}

}  // namespace papertrack::reconstruct
