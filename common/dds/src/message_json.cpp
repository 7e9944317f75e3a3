#include "papertrack/dds/message_json.hpp"

#include <algorithm>
#include <cmath>

#include "papertrack/dds/sample.hpp"

namespace papertrack::dds {
namespace {

using nlohmann::json;

json j(const papertrack_msg_Vec3& v) {
  return json::array({v.x, v.y, v.z});
}
// Interleaved coordinates as [[x, y, z], ...].
template <class Seq>
json tuples(const Seq& seq, std::size_t arity) {
  json a = json::array();
  const auto e = elements(seq);
  for (std::size_t i = 0; i + arity <= e.size(); i += arity) {
    json t = json::array();
    for (std::size_t k = 0; k < arity; ++k)
      t.push_back(e[i + k]);
    a.push_back(t);
  }
  return a;
}
json j(const papertrack_msg_Pose& p) {
  return {{"rotation", std::vector<double>(p.rotation, p.rotation + 9)},
          {"translation_m", std::vector<double>(p.translation_m, p.translation_m + 3)}};
}
const char* face(papertrack_msg_Face f) {
  return f == papertrack_msg_FACE_BACK ? "back" : "front";
}
const char* model(papertrack_msg_ModelKind k) {
  switch (k) {
    case papertrack_msg_MODEL_PHYSICS:
      return "physics";
    case papertrack_msg_MODEL_ISOMETRIC:
      return "isometric";
    default:
      return "softmax";
  }
}
// As models::to_string(NodeSupport) names them (the reconstruct JSON's words).
const char* support(papertrack_msg_NodeSupport s) {
  switch (s) {
    case papertrack_msg_NODE_DATA:
      return "data";
    case papertrack_msg_NODE_INTERPOLATED:
      return "interpolated";
    default:
      return "extrapolated";
  }
}
json j(const papertrack_msg_QuatPose& p) {
  return {{"quaternion_wxyz", std::vector<double>(p.quaternion_wxyz, p.quaternion_wxyz + 4)},
          {"translation_m", std::vector<double>(p.translation_m, p.translation_m + 3)}};
}
// The id as a string: 64 bits do not survive a JSON reader that parses numbers as doubles.
json j(const papertrack_msg_Incarnation& i) {
  return {{"random_id", std::to_string(i.random_id)},
          {"host", std::string(text(i.host))},
          {"started_ns", i.started_ns}};
}
const char* outcome(papertrack_msg_TaskOutcome o) {
  switch (o) {
    case papertrack_msg_TASK_SUCCEEDED:
      return "succeeded";
    case papertrack_msg_TASK_FAILED:
      return "failed";
    default:
      return "running";
  }
}
template <class Seq, class F>
json array_of(const Seq& seq, F f) {
  json a = json::array();
  for (const auto& e : elements(seq))
    a.push_back(f(e));
  return a;
}
std::string str(std::string_view s) {
  return std::string(s);
}
json hand(const papertrack_msg_HandState& h) {
  return {{"hand", h.hand},
          {"world_T_wrist", j(h.world_T_wrist)},
          {"finger_opening_m", h.finger_opening_m},
          {"fingertips", array_of(h.fingertips,
                                  [](const papertrack_msg_FingertipState& f) {
                                    return json{{"position_m", j(f.position_m)},
                                                {"in_contact", f.in_contact},
                                                {"normal_force_n", f.normal_force_n}};
                                  })},
          {"reached", h.reached},
          {"moving", h.moving},
          {"holding", h.holding},
          {"faults", h.faults}};
}

}  // namespace

nlohmann::json to_json(const CameraInfoMsg& m) {
  return {{"camera_id", str(text(m.camera_id))},
          {"width_px", m.width_px},
          {"height_px", m.height_px},
          {"camera_matrix", std::vector<double>(m.camera_matrix, m.camera_matrix + 9)},
          {"distortion", std::vector<double>(m.distortion, m.distortion + 5)},
          {"world_T_camera", j(m.world_T_camera)},
          {"frame_rate_hz", m.frame_rate_hz}};
}

nlohmann::json to_json(const Paper2DMsg& m) {
  return {{"camera_id", str(text(m.camera_id))},
          {"frame_number", m.frame_number},
          {"capture_time_ns", m.capture_time_ns},
          {"width_px", m.width_px},
          {"height_px", m.height_px},
          {"detect_duration_ms", m.detect_duration_ms},
          {"markers", array_of(m.markers, [](const papertrack_msg_Marker2D& mk) {
             json bars = json::array();
             for (int b = 0; b < 4; ++b)
               bars.push_back({mk.bars_px[2 * b], mk.bars_px[2 * b + 1]});
             return json{
                 {"id", mk.id},
                 {"face", face(mk.face)},
                 {"quality", mk.quality},
                 {"center_px", {mk.center_px[0], mk.center_px[1]}},
                 {"bars_px", bars},
                 {"dots", [&mk] {
                    json dots = json::array();
                    for (int k = 0; k < std::min<int>(mk.dot_count, 20); ++k)
                      dots.push_back(
                          {{"bar", mk.dot_bar[k]},
                           {"index", mk.dot_index[k]},
                           {"center_px", {mk.dot_center_px[2 * k], mk.dot_center_px[2 * k + 1]}}});
                    return dots;
                  }()}};
           })}};
}

nlohmann::json to_json(const Paper3DMsg& m) {
  return {{"model", model(m.model)},
          {"update_number", m.update_number},
          {"data_time_ns", m.data_time_ns},
          {"frames", array_of(m.frames,
                              [](const papertrack_msg_FrameRef& f) {
                                return json{{"camera_id", std::string(text(f.camera_id))},
                                            {"frame_number", f.frame_number},
                                            {"capture_time_ns", f.capture_time_ns}};
                              })},
          {"initialised", m.initialised},
          {"stale", m.stale},
          {"face_up", face(m.face_up)},
          {"world_T_sheet", j(m.world_T_sheet)},
          {"paper_width_mm", m.paper_width_mm},
          {"paper_height_mm", m.paper_height_mm},
          {"markers", array_of(m.markers,
                               [](const papertrack_msg_MarkerPose3D& mk) {
                                 return json{{"id", mk.id},
                                             {"seen", mk.seen},
                                             {"world_T_marker", j(mk.world_T_marker)}};
                               })},
          {"grid_cols", m.grid_cols},
          {"grid_rows", m.grid_rows},
          {"nodes_m", tuples(m.nodes_m, 3)},
          {"normals", tuples(m.normals, 3)},
          {"residual_rms_m", m.residual_rms_m},
          {"update_duration_s", m.update_duration_s},
          {"incarnation", j(m.incarnation)},
          {"node_support", array_of(m.node_support, support)},
          // An infinite uncertainty (no marker seen) becomes null, as JSON has no infinity.
          {"node_uncertainty_mm", array_of(m.node_uncertainty_mm, [](float u) {
             return std::isfinite(u) ? json(u) : json(nullptr);
           })}};
}

nlohmann::json to_json(const WorldStateMsg& m) {
  return {{"time_ns", m.time_ns},
          {"step", m.step},
          {"sheet_width_mm", m.sheet_width_mm},
          {"sheet_height_mm", m.sheet_height_mm},
          {"sheet_cols", m.sheet_cols},
          {"sheet_rows", m.sheet_rows},
          {"sheet_paper_mm", tuples(m.sheet_paper_mm, 2)},
          {"sheet_world_m", tuples(m.sheet_world_m, 3)},
          {"occluders", array_of(m.occluders,
                                 [](const papertrack_msg_OccluderCapsule& c) {
                                   return json{{"occluder", c.occluder},
                                               {"a_m", j(c.a_m)},
                                               {"b_m", j(c.b_m)},
                                               {"radius_m", c.radius_m},
                                               {"grey", c.grey}};
                                 })},
          {"table_grey", m.table_grey},
          {"robot_hands", array_of(m.robot_hands, hand)}};
}

nlohmann::json to_json(const RobotCommandMsg& m) {
  return {{"robot_id", str(text(m.robot_id))},
          {"sequence_number", m.sequence_number},
          {"time_ns", m.time_ns},
          {"hands", array_of(m.hands, [](const papertrack_msg_HandCommand& h) {
             return json{{"hand", h.hand},
                         {"world_T_wrist_target", j(h.world_T_wrist_target)},
                         {"finger_opening_m", h.finger_opening_m},
                         {"stiffness", h.stiffness},
                         {"max_speed_m_s", h.max_speed_m_s}};
           })}};
}

nlohmann::json to_json(const RobotStateMsg& m) {
  return {{"robot_id", str(text(m.robot_id))},
          {"time_ns", m.time_ns},
          {"last_command_sequence", m.last_command_sequence},
          {"hands", array_of(m.hands, hand)},
          {"incarnation", j(m.incarnation)}};
}

nlohmann::json to_json(const TaskStateMsg& m) {
  json path = json::array();
  for (const auto& name : elements(m.active_path))
    path.push_back(str(text(name)));
  return {{"task_id", str(text(m.task_id))},
          {"time_ns", m.time_ns},
          {"active_path", path},
          {"leaf_state", str(text(m.leaf_state))},
          {"time_in_state_s", m.time_in_state_s},
          {"last_event", str(text(m.last_event))},
          {"reason", str(text(m.reason))},
          {"transitions", m.transitions},
          {"retries", m.retries},
          {"outcome", outcome(m.outcome)},
          {"failure_cause", str(text(m.failure_cause))},
          {"incarnation", j(m.incarnation)}};
}

std::string key_of(const CameraInfoMsg& m) {
  return str(text(m.camera_id));
}
std::string key_of(const Paper2DMsg& m) {
  return str(text(m.camera_id));
}
std::string key_of(const Paper3DMsg&) {
  return {};
}
std::string key_of(const WorldStateMsg&) {
  return {};
}
std::string key_of(const RobotCommandMsg& m) {
  return str(text(m.robot_id));
}
std::string key_of(const RobotStateMsg& m) {
  return str(text(m.robot_id));
}
std::string key_of(const TaskStateMsg& m) {
  return str(text(m.task_id));
}

}  // namespace papertrack::dds
