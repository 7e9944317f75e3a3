#include "papertrack/dds/convert_paper3d.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include "papertrack/dds/convert_values.hpp"
#include "papertrack/dds/incarnation.hpp"

namespace papertrack::dds {

papertrack_msg_ModelKind to_msg(models::ModelKind kind) {
  switch (kind) {
    case models::ModelKind::kPhysics:
      return papertrack_msg_MODEL_PHYSICS;
    case models::ModelKind::kIsometric:
      return papertrack_msg_MODEL_ISOMETRIC;
    case models::ModelKind::kSoftMax:
      break;
  }
  return papertrack_msg_MODEL_SOFTMAX;
}
models::ModelKind from_msg(papertrack_msg_ModelKind kind) {
  switch (kind) {
    case papertrack_msg_MODEL_PHYSICS:
      return models::ModelKind::kPhysics;
    case papertrack_msg_MODEL_ISOMETRIC:
      return models::ModelKind::kIsometric;
    default:
      return models::ModelKind::kSoftMax;
  }
}

namespace {
void put3f(std::span<float> out, std::size_t i, const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k)
    out[3 * i + k] = static_cast<float>(v[k]);
}
Eigen::Vector3d get3f(std::span<const float> in, std::size_t i) {
  return {in[3 * i], in[3 * i + 1], in[3 * i + 2]};
}
}  // namespace

namespace {
papertrack_msg_NodeSupport to_msg(models::NodeSupport support) {
  switch (support) {
    case models::NodeSupport::kData:
      return papertrack_msg_NODE_DATA;
    case models::NodeSupport::kInterpolated:
      return papertrack_msg_NODE_INTERPOLATED;
    case models::NodeSupport::kExtrapolated:
      break;
  }
  return papertrack_msg_NODE_EXTRAPOLATED;
}
// From the wire's value, never loaded as the enum (a hostile writer's may be out of its range).
models::NodeSupport support_of(std::int32_t support) {
  switch (support) {
    case papertrack_msg_NODE_DATA:
      return models::NodeSupport::kData;
    case papertrack_msg_NODE_INTERPOLATED:
      return models::NodeSupport::kInterpolated;
    default:
      return models::NodeSupport::kExtrapolated;
  }
}
}  // namespace

Owned<Paper3DMsg> to_paper3d(const models::PaperState& s, std::span<const FrameRef> frames,
                             std::span<const models::NodeConfidence> confidence) {
  Owned<Paper3DMsg> m;
  stamp_incarnation(m->incarnation);
  m->model = to_msg(s.kind);
  m->update_number = s.updates;
  m->data_time_ns = to_ns(s.data_time_s);
  auto refs = resize(m->frames, frames.size(), kMaxCameras);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    assign(refs[i].camera_id, frames[i].camera_id);
    refs[i].frame_number = frames[i].frame_number;
    refs[i].capture_time_ns = frames[i].capture_time_ns;
  }
  m->initialised = s.initialised;
  m->stale = s.stale;
  m->face_up = to_msg(s.face_up);
  m->world_T_sheet = to_msg(s.world_T_sheet);
  const auto& g = s.surface;
  const std::size_t n = static_cast<std::size_t>(std::max(0, g.cols)) * std::max(0, g.rows);
  if (g.nodes_m.size() != n || g.normals.size() != g.nodes_m.size())
    throw std::invalid_argument("to_paper3d: the grid's node or normal count is not cols x rows");
  if (g.cols > 0xffff || g.rows > 0xffff) throw std::length_error("to_paper3d: grid too large");
  m->grid_cols = static_cast<std::uint16_t>(g.cols);
  m->grid_rows = static_cast<std::uint16_t>(g.rows);
  if (!g.paper_mm.empty()) {
    m->paper_width_mm = g.paper_mm.back().x();
    m->paper_height_mm = g.paper_mm.back().y();
  }
  if (n > kMaxNodes) throw std::length_error("to_paper3d: more than kMaxNodes nodes");
  auto nodes = resize(m->nodes_m, 3 * n, kMaxNodeCoords);
  auto normals = resize(m->normals, 3 * n, kMaxNodeCoords);
  for (std::size_t i = 0; i < n; ++i) {
    put3f(nodes, i, g.nodes_m[i]);
    put3f(normals, i, g.normals[i]);
  }
  if (!confidence.empty() && confidence.size() != n)
    throw std::invalid_argument("to_paper3d: the node confidence is not one per node");
  auto support = resize(m->node_support, confidence.size(), kMaxNodes);
  auto uncertainty = resize(m->node_uncertainty_mm, confidence.size(), kMaxNodes);
  for (std::size_t i = 0; i < confidence.size(); ++i) {
    support[i] = to_msg(confidence[i].support);
    uncertainty[i] = static_cast<float>(confidence[i].uncertainty_mm);
  }
  auto ms = resize(m->markers, s.markers.size(), kMaxMarkers);
  for (std::size_t i = 0; i < ms.size(); ++i) {
    ms[i].id = static_cast<std::uint16_t>(s.markers[i].id);
    ms[i].seen = s.markers[i].seen;
    ms[i].world_T_marker = to_msg(s.markers[i].world_T_marker);
  }
  m->residual_rms_m = s.residual_rms_m;
  m->update_duration_s = s.update_duration_s;
  return m;
}

std::vector<FrameRef> frames_of(const Paper3DMsg& m) {
  std::vector<FrameRef> frames;
  for (const auto& f : elements(m.frames))
    frames.push_back({std::string(text(f.camera_id)), f.frame_number, f.capture_time_ns});
  return frames;
}

std::vector<models::NodeConfidence> node_confidence_of(const Paper3DMsg& m) {
  const auto support = elements(m.node_support);
  const auto uncertainty = elements(m.node_uncertainty_mm);
  std::vector<models::NodeConfidence> confidence;
  if (support.size() != uncertainty.size()) return confidence;
  for (std::size_t i = 0; i < support.size(); ++i)
    confidence.push_back(
        {support_of(wire_value(support[i])), static_cast<double>(uncertainty[i]), 0.0});
  return confidence;
}

namespace {
bool finite_pose(const papertrack_msg_Pose& pose) {
  return std::all_of(std::begin(pose.rotation), std::end(pose.rotation),
                     [](double v) { return std::isfinite(v); }) &&
         std::all_of(std::begin(pose.translation_m), std::end(pose.translation_m),
                     [](double v) { return std::isfinite(v); });
}
}  // namespace

std::optional<std::string> why_malformed(const Paper3DMsg& m) {
  const std::int32_t model = wire_value(m.model);
  if (model != papertrack_msg_MODEL_SOFTMAX && model != papertrack_msg_MODEL_PHYSICS &&
      model != papertrack_msg_MODEL_ISOMETRIC)
    return "unknown model " + std::to_string(model);
  const std::int32_t face = wire_value(m.face_up);
  if (face != papertrack_msg_FACE_FRONT && face != papertrack_msg_FACE_BACK)
    return "unknown face " + std::to_string(face);
  if (!finite_pose(m.world_T_sheet)) return "world_T_sheet is not finite";
  if (!(std::isfinite(m.paper_width_mm) && m.paper_width_mm > 0 &&
        std::isfinite(m.paper_height_mm) && m.paper_height_mm > 0))
    return "paper size is not positive";
  const std::size_t coords = 3 * static_cast<std::size_t>(m.grid_cols) * m.grid_rows;
  if (m.nodes_m._length != coords || m.normals._length != coords)
    return std::to_string(m.nodes_m._length) + " node and " + std::to_string(m.normals._length) +
           " normal coordinates for a " + std::to_string(m.grid_cols) + " x " +
           std::to_string(m.grid_rows) + " grid";
  const auto finite = [](float v) { return std::isfinite(v); };
  const auto nodes = elements(m.nodes_m);
  const auto normals = elements(m.normals);
  if (!std::all_of(nodes.begin(), nodes.end(), finite)) return "a node is not finite";
  if (!std::all_of(normals.begin(), normals.end(), finite)) return "a normal is not finite";
  for (const auto& mk : elements(m.markers))
    if (!finite_pose(mk.world_T_marker))
      return "marker " + std::to_string(mk.id) + "'s pose is not finite";
  const std::size_t said = m.node_support._length;
  if (said != m.node_uncertainty_mm._length || (said != 0 && said != coords / 3))
    return std::to_string(m.node_support._length) + " node supports and " +
           std::to_string(m.node_uncertainty_mm._length) + " uncertainties for " +
           std::to_string(coords / 3) + " nodes";
  for (const auto& support : elements(m.node_support)) {
    const std::int32_t value = wire_value(support);
    if (value != papertrack_msg_NODE_DATA && value != papertrack_msg_NODE_INTERPOLATED &&
        value != papertrack_msg_NODE_EXTRAPOLATED)
      return "unknown node support " + std::to_string(value);
  }
  for (const float u : elements(m.node_uncertainty_mm))
    if (!(u >= 0.0f)) return "a node uncertainty is negative or NaN";
  return std::nullopt;
}

models::PaperState to_paper_state(const Paper3DMsg& m) {
  models::PaperState s;
  s.kind = from_msg(m.model);
  s.updates = m.update_number;
  s.data_time_s = to_seconds(m.data_time_ns);
  s.initialised = m.initialised;
  s.stale = m.stale;
  s.face_up = from_msg(m.face_up);
  s.world_T_sheet = from_msg(m.world_T_sheet);
  auto& g = s.surface;
  g.cols = m.grid_cols;
  g.rows = m.grid_rows;
  const auto nodes = elements(m.nodes_m);
  const auto normals = elements(m.normals);
  const std::size_t n =
      std::min({static_cast<std::size_t>(g.cols) * g.rows, nodes.size() / 3, normals.size() / 3});
  if (n != static_cast<std::size_t>(g.cols) * g.rows) g.cols = g.rows = 0;  // malformed: no grid
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      g.paper_mm.emplace_back(g.cols > 1 ? c * m.paper_width_mm / (g.cols - 1) : 0.0,
                              g.rows > 1 ? r * m.paper_height_mm / (g.rows - 1) : 0.0);
  for (std::size_t i = 0; i < g.paper_mm.size(); ++i) {
    g.nodes_m.push_back(get3f(nodes, i));
    g.normals.push_back(get3f(normals, i));
  }
  for (const auto& mk : elements(m.markers))
    s.markers.push_back({mk.id, mk.seen, from_msg(mk.world_T_marker)});
  s.residual_rms_m = m.residual_rms_m;
  s.update_duration_s = m.update_duration_s;
  return s;
}

}  // namespace papertrack::dds
