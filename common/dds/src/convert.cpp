#include "papertrack/dds/convert.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "papertrack/markers/codes.hpp"

namespace papertrack::dds {

papertrack_msg_Pose to_msg(const Eigen::Isometry3d& pose) {
  papertrack_msg_Pose m{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      m.rotation[3 * r + c] = pose.linear()(r, c);
    m.translation_m[r] = pose.translation()(r);
  }
  return m;
}

Eigen::Isometry3d from_msg(const papertrack_msg_Pose& m) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      pose.linear()(r, c) = m.rotation[3 * r + c];
    pose.translation()(r) = m.translation_m[r];
  }
  return pose;
}

papertrack_msg_Face to_msg(markers::Face face) {
  return face == markers::Face::kBack ? papertrack_msg_FACE_BACK : papertrack_msg_FACE_FRONT;
}
markers::Face from_msg(papertrack_msg_Face face) {
  return face == papertrack_msg_FACE_BACK ? markers::Face::kBack : markers::Face::kFront;
}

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
papertrack_msg_Vec3 to_vec3(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
Eigen::Vector3d from_vec3(const papertrack_msg_Vec3& v) {
  return {v.x, v.y, v.z};
}
void put3f(std::span<float> out, std::size_t i, const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k)
    out[3 * i + k] = static_cast<float>(v[k]);
}
Eigen::Vector3d get3f(std::span<const float> in, std::size_t i) {
  return {in[3 * i], in[3 * i + 1], in[3 * i + 2]};
}
}  // namespace

// ---- CameraInfo

Owned<CameraInfoMsg> to_camera_info(const geometry::PinholeCamera& camera) {
  Owned<CameraInfoMsg> m;
  assign(m->camera_id, camera.id());
  const auto& in = camera.intrinsics();
  m->width_px = static_cast<std::uint32_t>(in.width_px);
  m->height_px = static_cast<std::uint32_t>(in.height_px);
  const Eigen::Matrix3d k = in.camera_matrix();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      m->camera_matrix[3 * r + c] = k(r, c);
  const auto& d = in.distortion;
  m->distortion[0] = d.k1;
  m->distortion[1] = d.k2;
  m->distortion[2] = d.p1;
  m->distortion[3] = d.p2;
  m->distortion[4] = d.k3;
  m->world_T_camera = to_msg(camera.world_T_camera());
  m->frame_rate_hz = camera.frame_rate_hz();
  return m;
}

geometry::PinholeCamera to_camera(const CameraInfoMsg& m) {
  geometry::CameraIntrinsics in;
  in.fx = m.camera_matrix[0];
  in.skew = m.camera_matrix[1];
  in.cx = m.camera_matrix[2];
  in.fy = m.camera_matrix[4];
  in.cy = m.camera_matrix[5];
  in.distortion = {m.distortion[0], m.distortion[1], m.distortion[2], m.distortion[3],
                   m.distortion[4]};
  if (m.width_px > 1u << 20 || m.height_px > 1u << 20)
    throw std::invalid_argument("CameraInfo: image size out of range");
  in.width_px = static_cast<int>(m.width_px);
  in.height_px = static_cast<int>(m.height_px);
  return geometry::PinholeCamera(std::string(text(m.camera_id)), in, from_msg(m.world_T_camera),
                                 m.frame_rate_hz);
}

// ---- Paper2D

Owned<Paper2DMsg> to_paper2d(const Paper2DHeader& header,
                             std::span<const vision::DetectedMarker> markers) {
  Owned<Paper2DMsg> m;
  assign(m->camera_id, header.camera_id);
  m->frame_number = header.frame_number;
  m->capture_time_ns = header.capture_time_ns;
  m->width_px = static_cast<std::uint32_t>(std::max(0, header.width_px));
  m->height_px = static_cast<std::uint32_t>(std::max(0, header.height_px));
  m->detect_duration_ms = static_cast<float>(header.detect_duration_ms);

  std::vector<std::size_t> order(markers.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (order.size() > kMaxMarkers) {
    // Keep the best: stable, so equal qualities keep the detector's order.
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return markers[a].quality > markers[b].quality;
    });
    order.resize(kMaxMarkers);
    std::sort(order.begin(), order.end());
  }
  auto out = resize(m->markers, order.size(), kMaxMarkers);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto& d = markers[order[k]];
    auto& o = out[k];
    o.id = static_cast<std::uint16_t>(d.id);
    o.face = to_msg(d.face);
    o.quality = static_cast<float>(d.quality);
    o.center_px[0] = d.center_px.x;
    o.center_px[1] = d.center_px.y;
    for (int b = 0; b < markers::kBarCount; ++b) {
      o.bars_px[2 * b] = d.bars_px[b].x;
      o.bars_px[2 * b + 1] = d.bars_px[b].y;
    }
    const auto dots = d.dots();
    const std::size_t n = std::min(dots.size(), kMaxDotsPerMarker);
    o.dot_count = static_cast<std::uint8_t>(n);
    for (std::size_t j = 0; j < n; ++j) {
      o.dot_bar[j] = static_cast<std::uint8_t>(dots[j].bar);
      o.dot_index[j] = static_cast<std::uint8_t>(dots[j].index);
      o.dot_center_px[2 * j] = dots[j].center_px.x;
      o.dot_center_px[2 * j + 1] = dots[j].center_px.y;
    }
  }
  return m;
}

Paper2DHeader header_of(const Paper2DMsg& m) {
  return {std::string(text(m.camera_id)),
          m.frame_number,
          m.capture_time_ns,
          static_cast<int>(m.width_px),
          static_cast<int>(m.height_px),
          static_cast<double>(m.detect_duration_ms)};
}

std::vector<vision::DetectedMarker> to_detected_markers(const Paper2DMsg& m) {
  std::vector<vision::DetectedMarker> result;
  for (const auto& o : elements(m.markers)) {
    vision::DetectedMarker d;
    d.id = o.id;
    d.code = markers::code_of_id(std::min<int>(o.id, 1295));
    d.face = from_msg(o.face);
    d.quality = o.quality;
    d.center_px = {o.center_px[0], o.center_px[1]};
    for (int b = 0; b < markers::kBarCount; ++b)
      d.bars_px[b] = {o.bars_px[2 * b], o.bars_px[2 * b + 1]};
    d.dot_count = std::min<int>(o.dot_count, static_cast<int>(kMaxDotsPerMarker));
    for (int j = 0; j < d.dot_count; ++j) {
      d.dot_storage[j].bar = o.dot_bar[j];
      d.dot_storage[j].index = o.dot_index[j];
      d.dot_storage[j].center_px = {o.dot_center_px[2 * j], o.dot_center_px[2 * j + 1]};
    }
    result.push_back(d);
  }
  return result;
}

// ---- Paper3D

Owned<Paper3DMsg> to_paper3d(const models::PaperState& s, std::span<const FrameRef> frames) {
  Owned<Paper3DMsg> m;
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

// ---- WorldState

Owned<WorldStateMsg> to_world_state(const sim::WorldState& w, std::uint64_t step,
                                    std::span<const papertrack_msg_HandState> robot_hands) {
  Owned<WorldStateMsg> m;
  m->time_ns = to_ns(w.time_s);
  m->step = step;
  const auto& sh = w.sheet;
  m->sheet_width_mm = sh.width_mm;
  m->sheet_height_mm = sh.height_mm;
  if (sh.cols < 0 || sh.rows < 0 || sh.cols > 0xffff || sh.rows > 0xffff ||
      sh.nodes_m.size() != static_cast<std::size_t>(sh.cols) * sh.rows)
    throw std::invalid_argument("to_world_state: malformed sheet mesh");
  m->sheet_cols = static_cast<std::uint16_t>(sh.cols);
  m->sheet_rows = static_cast<std::uint16_t>(sh.rows);
  if (sh.nodes_m.size() > kMaxNodes) throw std::length_error("to_world_state: too many nodes");
  auto paper = resize(m->sheet_paper_mm, 2 * sh.nodes_m.size(), kMaxNodePaperCoords);
  auto world = resize(m->sheet_world_m, 3 * sh.nodes_m.size(), kMaxNodeCoords);
  for (int j = 0; j < sh.rows; ++j)
    for (int i = 0; i < sh.cols; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * sh.cols + i;
      paper[2 * k] = static_cast<float>(sh.cols > 1 ? i * sh.width_mm / (sh.cols - 1) : 0.0);
      paper[2 * k + 1] = static_cast<float>(sh.rows > 1 ? j * sh.height_mm / (sh.rows - 1) : 0.0);
      for (int c = 0; c < 3; ++c)
        world[3 * k + c] = sh.node(i, j)[c];
    }
  std::size_t capsules = 0;
  for (const auto& h : w.hands)
    capsules += h.parts.size();
  auto cs = resize(m->occluders, capsules, kMaxCapsules);
  std::size_t k = 0;
  for (std::size_t h = 0; h < w.hands.size(); ++h)
    for (const auto& c : w.hands[h].parts) {
      cs[k].occluder = static_cast<std::uint16_t>(h);
      cs[k].a_m = to_vec3(c.a_m);
      cs[k].b_m = to_vec3(c.b_m);
      cs[k].radius_m = c.radius_m;
      cs[k].grey = static_cast<float>(w.hands[h].grey);
      ++k;
    }
  m->table_grey = w.table_grey;
  auto hs = resize(m->robot_hands, robot_hands.size(), kMaxHands);
  std::copy(robot_hands.begin(), robot_hands.end(), hs.begin());
  return m;
}

sim::WorldState to_sim_world(const WorldStateMsg& m) {
  sim::WorldState w;
  w.time_s = to_seconds(m.time_ns);
  w.sheet.width_mm = m.sheet_width_mm;
  w.sheet.height_mm = m.sheet_height_mm;
  const auto world = elements(m.sheet_world_m);
  if (world.size() == 3 * static_cast<std::size_t>(m.sheet_cols) * m.sheet_rows) {
    w.sheet.cols = m.sheet_cols;
    w.sheet.rows = m.sheet_rows;
    for (std::size_t k = 0; k < world.size(); k += 3)
      w.sheet.nodes_m.emplace_back(world[k], world[k + 1], world[k + 2]);
  }
  for (const auto& c : elements(m.occluders)) {
    if (c.occluder >= kMaxCapsules) continue;  // a malformed index: no hand
    if (c.occluder >= w.hands.size()) w.hands.resize(c.occluder + 1u);
    auto& h = w.hands[c.occluder];
    h.grey = c.grey;
    h.parts.push_back({from_vec3(c.a_m), from_vec3(c.b_m), c.radius_m});
  }
  w.table_grey = m.table_grey;
  return w;
}

}  // namespace papertrack::dds
