#include "papertrack/sim/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>

#include "papertrack/markers/marker_geometry.hpp"
#include "papertrack/sim/hands.hpp"
#include "papertrack/sim/sheet_raycast.hpp"

namespace papertrack::sim {

std::string_view to_string(TruthPointKind kind) {
  switch (kind) {
    case TruthPointKind::kCenter:
      return "center";
    case TruthPointKind::kCorner:
      return "corner";
    case TruthPointKind::kDot:
      return "dot";
  }
  return "?";
}

FrameTruth place_truth_points(const WorldState& state, const markers::SheetLayout& layout) {
  const SheetMesh& sheet = state.sheet;
  if (std::abs(sheet.width_mm - layout.spec().width_mm) > 0.01 ||
      std::abs(sheet.height_mm - layout.spec().height_mm) > 0.01) {
    throw std::invalid_argument("ground truth: the sheet mesh and the layout differ in paper size");
  }
  FrameTruth truth;
  truth.time_s = state.time_s;
  auto add = [&](TruthPointKind kind, int id, int bar, int index, markers::Point2 paper) {
    TruthPoint p;
    p.kind = kind;
    p.marker_id = id;
    p.bar = bar;
    p.index = index;
    p.paper_mm = paper;
    p.world_m = sheet.point_m(paper.x, paper.y);
    p.front_normal = sheet.front_normal(paper.x, paper.y);
    truth.points.push_back(p);
  };
  for (const markers::PlacedMarker& m : layout.markers()) {
    MarkerTruth mt;
    mt.marker_id = m.id;
    mt.first_point = truth.points.size();
    add(TruthPointKind::kCenter, m.id, 0, 0, m.center_mm);
    const double x0 = m.origin_mm.x, y0 = m.origin_mm.y;
    const double x1 = x0 + m.width_mm, y1 = y0 + m.height_mm;
    const markers::Point2 corners[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    for (int k = 0; k < 4; ++k)
      add(TruthPointKind::kCorner, m.id, 0, k, corners[k]);
    for (const markers::PlacedDot& d : m.dots) {
      add(TruthPointKind::kDot, m.id, d.bar, d.index, d.center_mm);
    }
    mt.point_count = truth.points.size() - mt.first_point;
    truth.markers.push_back(mt);
  }
  return truth;
}

namespace {

// The narrowest imaged one-unit strip along the marker's axes, over its points: at each point the
// image Jacobian J = [Jx Jy] of one marker unit along paper x and y (central differences of half
// a unit), and the width of a strip running along y, |det J| / |Jy|, and along x, |det J| / |Jx|.
double narrowest_gap_px(const SheetMesh& sheet, const geometry::PinholeCamera& camera,
                        const FrameTruth& truth, const MarkerTruth& mt,
                        const markers::SheetLayout& layout) {
  const markers::PlacedMarker* m = layout.find(mt.marker_id);
  if (m == nullptr) return 0.0;
  const double ux = m->width_mm / markers::kMarkerWidthUnits;
  const double uy = m->height_mm / markers::kMarkerHeightUnits;
  auto pixel = [&](double x_mm, double y_mm) {
    return camera.project(sheet.point_m(std::clamp(x_mm, 0.0, sheet.width_mm),
                                        std::clamp(y_mm, 0.0, sheet.height_mm)));
  };
  double narrowest = std::numeric_limits<double>::infinity();
  for (std::size_t k = mt.first_point; k < mt.first_point + mt.point_count; ++k) {
    const markers::Point2 p = truth.points[k].paper_mm;
    const auto x0 = pixel(p.x - 0.5 * ux, p.y), x1 = pixel(p.x + 0.5 * ux, p.y);
    const auto y0 = pixel(p.x, p.y - 0.5 * uy), y1 = pixel(p.x, p.y + 0.5 * uy);
    if (!x0 || !x1 || !y0 || !y1) return 0.0;
    const Eigen::Vector2d jx = *x1 - *x0, jy = *y1 - *y0;
    const double det = std::abs(jx.x() * jy.y() - jx.y() * jy.x());
    if (!(jx.norm() > 0) || !(jy.norm() > 0)) return 0.0;
    narrowest = std::min({narrowest, det / jx.norm(), det / jy.norm()});
  }
  return std::isfinite(narrowest) ? narrowest : 0.0;
}

}  // namespace

FrameTruth compute_ground_truth(const WorldState& state, const markers::SheetLayout& layout,
                                const std::vector<geometry::PinholeCamera>& cameras,
                                const GroundTruthOptions& options) {
  FrameTruth truth = place_truth_points(state, layout);
  const SheetRaycaster raycaster(state.sheet);
  const double exclude_mm = options.self_exclusion_cells *
                            std::hypot(raycaster.cell_width_mm(), raycaster.cell_height_mm());
  const double cos_max = std::cos(options.max_view_angle_rad);
  for (const geometry::PinholeCamera& camera : cameras) {
    CameraTruth ct;
    ct.camera_id = camera.id();
    ct.points.reserve(truth.points.size());
    const Eigen::Vector3d eye = camera.position_world();
    for (const TruthPoint& p : truth.points) {
      PointView v;
      const auto pixel = camera.project(p.world_m);
      if (!pixel) {
        v.flags = kBehind;
      } else {
        v.pixel_px = *pixel;
        if (!camera.sees(p.world_m)) v.flags |= kOutside;
      }
      const Eigen::Vector3d to_eye = eye - p.world_m;
      const double distance = to_eye.norm();
      const double cos_angle = distance > 0 ? p.front_normal.dot(to_eye) / distance : 1.0;
      v.face = cos_angle >= 0 ? markers::Face::kFront : markers::Face::kBack;
      v.view_angle_rad = std::acos(std::min(1.0, std::abs(cos_angle)));
      if (std::abs(cos_angle) < cos_max) v.flags |= kGrazing;
      if (!(v.flags & kBehind)) {
        for (const HandShape& hand : state.hands) {
          if (std::any_of(hand.parts.begin(), hand.parts.end(), [&](const Capsule& c) {
                return segment_hits_capsule(eye, p.world_m, c);
              })) {
            v.flags |= kHiddenByHand;
            break;
          }
        }
        if (raycaster.segment_blocked(eye, p.world_m, p.paper_mm.x, p.paper_mm.y, exclude_mm)) {
          v.flags |= kHiddenBySheet;
        }
      }
      ct.points.push_back(v);
    }
    for (const MarkerTruth& mt : truth.markers) {
      MarkerView mv;
      mv.marker_id = mt.marker_id;
      const PointView& centre = ct.points[mt.first_point];
      mv.face = centre.face;
      bool same_face = true;
      for (std::size_t k = mt.first_point; k < mt.first_point + mt.point_count; ++k) {
        if (ct.points[k].visible()) ++mv.visible_points;
        if (ct.points[k].face != centre.face) same_face = false;
      }
      mv.fully_visible = same_face && mv.visible_points == static_cast<int>(mt.point_count);
      mv.min_gap_px = narrowest_gap_px(state.sheet, camera, truth, mt, layout);
      const Eigen::Vector3d centre_normal = truth.points[mt.first_point].front_normal;
      for (std::size_t k = mt.first_point; k < mt.first_point + mt.point_count; ++k) {
        const double cos_bend =
            std::clamp(centre_normal.dot(truth.points[k].front_normal), -1.0, 1.0);
        mv.bend_rad = std::max(mv.bend_rad, std::acos(cos_bend));
      }
      mv.readable = mv.fully_visible && mv.min_gap_px >= options.min_readable_gap_px &&
                    mv.bend_rad <= options.max_readable_bend_rad;
      const PointView* c = &ct.points[mt.first_point + 1];
      if (!((c[0].flags | c[1].flags | c[2].flags | c[3].flags) & kBehind)) {
        mv.height_px =
            0.5 * ((c[3].pixel_px - c[0].pixel_px).norm() + (c[2].pixel_px - c[1].pixel_px).norm());
      }
      ct.markers.push_back(mv);
    }
    truth.cameras.push_back(std::move(ct));
  }
  return truth;
}

std::vector<int> markers_unseen(const FrameTruth& truth) {
  std::vector<int> unseen;
  for (std::size_t m = 0; m < truth.markers.size(); ++m) {
    const bool seen = std::any_of(truth.cameras.begin(), truth.cameras.end(),
                                  [&](const CameraTruth& c) { return c.markers[m].fully_visible; });
    if (!seen) unseen.push_back(truth.markers[m].marker_id);
  }
  return unseen;
}

// ---- JSON
// ----------------------------------------------------------------------------------------

namespace {

using nlohmann::json;
using out_json = nlohmann::ordered_json;  // written in a readable order
constexpr std::string_view kFormat = "papertrack-gt/1";

struct FlagName {
  std::uint8_t bit;
  const char* name;
};
constexpr FlagName kFlagNames[] = {{kBehind, "behind"},
                                   {kOutside, "outside"},
                                   {kGrazing, "grazing"},
                                   {kHiddenByHand, "hand"},
                                   {kHiddenBySheet, "sheet"}};

// Written values are rounded to decimal steps far below anything measured (world 0.1 um, pixels
// 1e-4 px, angles 1e-3 degree), which halves the file: doubles print shortest-round-trip, and
// n / 10^k is the double nearest to that decimal.
double q(double v, double per_unit) {
  return std::round(v * per_unit) / per_unit;
}
constexpr double kWorld = 1e7, kPaper = 1e6, kNormal = 1e7, kPixel = 1e4, kAngle = 1e3;

out_json vec(const Eigen::Vector3d& v, double per_unit) {
  return out_json::array({q(v.x(), per_unit), q(v.y(), per_unit), q(v.z(), per_unit)});
}
out_json vec(const markers::Point2& p) {
  return out_json::array({q(p.x, kPaper), q(p.y, kPaper)});
}

out_json point_json(const TruthPoint& p) {
  out_json j;
  if (p.kind == TruthPointKind::kDot) {
    j["bar"] = p.bar;
    j["index"] = p.index;
  }
  j["paper_mm"] = vec(p.paper_mm);
  j["world_m"] = vec(p.world_m, kWorld);
  j["normal"] = vec(p.front_normal, kNormal);
  return j;
}

out_json view_json(const PointView& v) {
  out_json j;
  j["px"] = (v.flags & kBehind)
                ? out_json(nullptr)
                : out_json::array({q(v.pixel_px.x(), kPixel), q(v.pixel_px.y(), kPixel)});
  j["visible"] = v.visible();
  j["face"] = markers::to_string(v.face);
  j["angle_deg"] = q(v.view_angle_rad * 180.0 / std::numbers::pi, kAngle);
  out_json flags = out_json::array();
  for (const FlagName& f : kFlagNames) {
    if (v.flags & f.bit) flags.push_back(f.name);
  }
  j["flags"] = flags;
  return j;
}

out_json frame_json(const TruthFrame& frame) {
  const WorldState& s = frame.state;
  const FrameTruth& t = frame.truth;
  out_json j;
  j["time_s"] = s.time_s;
  out_json nodes = out_json::array();
  for (const Eigen::Vector3d& p : s.sheet.nodes_m)
    nodes.push_back(vec(p, kWorld));
  j["sheet"] = {{"paper_mm", {s.sheet.width_mm, s.sheet.height_mm}},
                {"grid", {s.sheet.cols, s.sheet.rows}},
                {"nodes_m", nodes}};
  out_json hands = out_json::array();
  for (const HandShape& h : s.hands) {
    out_json caps = out_json::array();
    for (const Capsule& c : h.parts) {
      caps.push_back({{"a_m", vec(c.a_m, kWorld)},
                      {"b_m", vec(c.b_m, kWorld)},
                      {"radius_m", q(c.radius_m, kWorld)}});
    }
    hands.push_back({{"grey", h.grey}, {"capsules", caps}});
  }
  j["hands"] = hands;
  j["table_grey"] = s.table_grey;
  out_json marks = out_json::array();
  for (const MarkerTruth& m : t.markers) {
    out_json mj;
    mj["id"] = m.marker_id;
    mj["center"] = point_json(t.points[m.first_point]);
    out_json corners = out_json::array(), dots = out_json::array();
    for (std::size_t k = 1; k < m.point_count; ++k) {
      const TruthPoint& p = t.points[m.first_point + k];
      (p.kind == TruthPointKind::kCorner ? corners : dots).push_back(point_json(p));
    }
    mj["corners"] = corners;
    mj["dots"] = dots;
    marks.push_back(mj);
  }
  j["markers"] = marks;
  out_json cams = out_json::array();
  for (const CameraTruth& c : t.cameras) {
    out_json cm = out_json::array();
    for (std::size_t mi = 0; mi < t.markers.size(); ++mi) {
      const MarkerTruth& m = t.markers[mi];
      const MarkerView& v = c.markers[mi];
      out_json mj;
      mj["id"] = v.marker_id;
      mj["fully_visible"] = v.fully_visible;
      mj["face"] = markers::to_string(v.face);
      mj["visible_points"] = v.visible_points;
      mj["height_px"] = q(v.height_px, kPixel);
      mj["min_gap_px"] = q(v.min_gap_px, kPixel);
      mj["bend_deg"] = q(v.bend_rad * 180.0 / std::numbers::pi, kAngle);
      mj["readable"] = v.readable;
      mj["center"] = view_json(c.points[m.first_point]);
      out_json corners = out_json::array(), dots = out_json::array();
      for (std::size_t k = 1; k < m.point_count; ++k) {
        const std::size_t at = m.first_point + k;
        (t.points[at].kind == TruthPointKind::kCorner ? corners : dots)
            .push_back(view_json(c.points[at]));
      }
      mj["corners"] = corners;
      mj["dots"] = dots;
      cm.push_back(mj);
    }
    cams.push_back({{"id", c.camera_id}, {"markers", cm}});
  }
  j["cameras"] = cams;
  return j;
}

// Reading: every accessor names what it wanted, so an error says where the file is wrong.
[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::runtime_error("gt.json: " + where + ": " + what);
}

const json& field(const json& j, const char* key, const std::string& where) {
  if (!j.is_object()) fail(where, "expected an object");
  const auto it = j.find(key);
  if (it == j.end()) fail(where, std::string("missing \"") + key + "\"");
  return *it;
}

double number(const json& j, const std::string& where) {
  if (!j.is_number()) fail(where, "expected a number");
  return j.get<double>();
}

int integer(const json& j, const std::string& where) {
  if (!j.is_number_integer()) fail(where, "expected an integer");
  return j.get<int>();
}

const json& array(const json& j, const std::string& where, std::size_t size = 0) {
  if (!j.is_array()) fail(where, "expected an array");
  if (size != 0 && j.size() != size) fail(where, "expected " + std::to_string(size) + " elements");
  return j;
}

Eigen::Vector3d vec3(const json& j, const std::string& where) {
  array(j, where, 3);
  return {number(j[0], where), number(j[1], where), number(j[2], where)};
}

markers::Point2 vec2(const json& j, const std::string& where) {
  array(j, where, 2);
  return {number(j[0], where), number(j[1], where)};
}

markers::Face face_of(const json& j, const std::string& where) {
  const std::string name = j.is_string() ? j.get<std::string>() : std::string();
  if (name == "front") return markers::Face::kFront;
  if (name == "back") return markers::Face::kBack;
  fail(where, "expected \"front\" or \"back\"");
}

TruthPoint point_from(const json& j, TruthPointKind kind, int id, int index,
                      const std::string& where) {
  TruthPoint p;
  p.kind = kind;
  p.marker_id = id;
  p.index = index;
  if (kind == TruthPointKind::kDot) {
    p.bar = integer(field(j, "bar", where), where + ".bar");
    p.index = integer(field(j, "index", where), where + ".index");
  }
  p.paper_mm = vec2(field(j, "paper_mm", where), where + ".paper_mm");
  p.world_m = vec3(field(j, "world_m", where), where + ".world_m");
  p.front_normal = vec3(field(j, "normal", where), where + ".normal");
  return p;
}

PointView view_from(const json& j, const std::string& where) {
  PointView v;
  const json& px = field(j, "px", where);
  if (!px.is_null()) {
    const markers::Point2 p = vec2(px, where + ".px");
    v.pixel_px = {p.x, p.y};
  }
  v.face = face_of(field(j, "face", where), where + ".face");
  v.view_angle_rad =
      number(field(j, "angle_deg", where), where + ".angle_deg") * std::numbers::pi / 180.0;
  for (const json& f : array(field(j, "flags", where), where + ".flags")) {
    bool known = false;
    const std::string name = f.is_string() ? f.get<std::string>() : f.dump();
    for (const FlagName& n : kFlagNames) {
      if (name == n.name) {
        v.flags |= n.bit;
        known = true;
      }
    }
    if (!known) fail(where + ".flags", "unknown flag " + name);
  }
  if (px.is_null() != bool(v.flags & kBehind)) fail(where, "px is null exactly when \"behind\"");
  return v;
}

TruthFrame frame_from(const json& j, const std::string& where) {
  TruthFrame frame;
  WorldState& s = frame.state;
  FrameTruth& t = frame.truth;
  s.time_s = t.time_s = number(field(j, "time_s", where), where + ".time_s");
  const json& sheet = field(j, "sheet", where);
  const markers::Point2 paper =
      vec2(field(sheet, "paper_mm", where + ".sheet"), where + ".paper_mm");
  s.sheet.width_mm = paper.x;
  s.sheet.height_mm = paper.y;
  const json& grid = array(field(sheet, "grid", where + ".sheet"), where + ".sheet.grid", 2);
  s.sheet.cols = integer(grid[0], where + ".sheet.grid");
  s.sheet.rows = integer(grid[1], where + ".sheet.grid");
  const json& nodes = array(field(sheet, "nodes_m", where + ".sheet"), where + ".sheet.nodes_m");
  if (s.sheet.cols < 2 || s.sheet.rows < 2 ||
      nodes.size() != static_cast<std::size_t>(s.sheet.cols) * s.sheet.rows) {
    fail(where + ".sheet", "grid needs cols, rows >= 2 and cols * rows nodes");
  }
  for (const json& n : nodes)
    s.sheet.nodes_m.push_back(vec3(n, where + ".sheet.nodes_m"));
  for (const json& h : array(field(j, "hands", where), where + ".hands")) {
    HandShape hand;
    hand.grey = number(field(h, "grey", where + ".hands"), where + ".hands.grey");
    for (const json& c : array(field(h, "capsules", where + ".hands"), where + ".hands.capsules")) {
      const std::string w = where + ".hands.capsules";
      Capsule cap;
      cap.a_m = vec3(field(c, "a_m", w), w + ".a_m");
      cap.b_m = vec3(field(c, "b_m", w), w + ".b_m");
      cap.radius_m = number(field(c, "radius_m", w), w + ".radius_m");
      hand.parts.push_back(cap);
    }
    s.hands.push_back(hand);
  }
  s.table_grey = number(field(j, "table_grey", where), where + ".table_grey");
  const json& marks = array(field(j, "markers", where), where + ".markers");
  for (std::size_t mi = 0; mi < marks.size(); ++mi) {
    const std::string w = where + ".markers[" + std::to_string(mi) + "]";
    const json& m = marks[mi];
    MarkerTruth mt;
    mt.marker_id = integer(field(m, "id", w), w + ".id");
    mt.first_point = t.points.size();
    t.points.push_back(
        point_from(field(m, "center", w), TruthPointKind::kCenter, mt.marker_id, 0, w + ".center"));
    const json& corners = array(field(m, "corners", w), w + ".corners", 4);
    for (int k = 0; k < 4; ++k) {
      t.points.push_back(point_from(corners[static_cast<std::size_t>(k)], TruthPointKind::kCorner,
                                    mt.marker_id, k, w + ".corners"));
    }
    for (const json& d : array(field(m, "dots", w), w + ".dots")) {
      t.points.push_back(point_from(d, TruthPointKind::kDot, mt.marker_id, 0, w + ".dots"));
    }
    mt.point_count = t.points.size() - mt.first_point;
    t.markers.push_back(mt);
  }
  for (const json& c : array(field(j, "cameras", where), where + ".cameras")) {
    CameraTruth ct;
    const json& id = field(c, "id", where + ".cameras");
    if (!id.is_string()) fail(where + ".cameras.id", "expected a string");
    ct.camera_id = id.get<std::string>();
    const std::string w = where + ".cameras[" + ct.camera_id + "]";
    const json& cm = array(field(c, "markers", w), w + ".markers");
    if (cm.size() != t.markers.size()) fail(w + ".markers", "one entry per marker expected");
    ct.points.resize(t.points.size());
    for (std::size_t mi = 0; mi < cm.size(); ++mi) {
      const MarkerTruth& mt = t.markers[mi];
      const std::string wm = w + ".markers[" + std::to_string(mi) + "]";
      const json& m = cm[mi];
      MarkerView mv;
      mv.marker_id = integer(field(m, "id", wm), wm + ".id");
      if (mv.marker_id != mt.marker_id) fail(wm + ".id", "markers out of order");
      const json& fv = field(m, "fully_visible", wm);
      if (!fv.is_boolean()) fail(wm + ".fully_visible", "expected true or false");
      mv.fully_visible = fv.get<bool>();
      mv.face = face_of(field(m, "face", wm), wm + ".face");
      mv.visible_points = integer(field(m, "visible_points", wm), wm + ".visible_points");
      mv.height_px = number(field(m, "height_px", wm), wm + ".height_px");
      mv.min_gap_px = number(field(m, "min_gap_px", wm), wm + ".min_gap_px");
      mv.bend_rad = number(field(m, "bend_deg", wm), wm + ".bend_deg") * std::numbers::pi / 180.0;
      const json& readable = field(m, "readable", wm);
      if (!readable.is_boolean()) fail(wm + ".readable", "expected true or false");
      mv.readable = readable.get<bool>();
      ct.points[mt.first_point] = view_from(field(m, "center", wm), wm + ".center");
      const json& corners = array(field(m, "corners", wm), wm + ".corners", 4);
      const json& dots = array(field(m, "dots", wm), wm + ".dots");
      if (dots.size() + 5 != mt.point_count) fail(wm + ".dots", "one view per dot expected");
      for (std::size_t k = 0; k < 4; ++k) {
        ct.points[mt.first_point + 1 + k] = view_from(corners[k], wm + ".corners");
      }
      for (std::size_t k = 0; k < dots.size(); ++k) {
        ct.points[mt.first_point + 5 + k] = view_from(dots[k], wm + ".dots");
      }
      ct.markers.push_back(mv);
    }
    t.cameras.push_back(std::move(ct));
  }
  return frame;
}

}  // namespace

std::string frame_to_json(const TruthFrame& frame) {
  return frame_json(frame).dump();
}

std::string ground_truth_to_json(const GroundTruthHeader& header,
                                 const std::vector<TruthFrame>& frames) {
  out_json j;
  j["format"] = kFormat;
  j["scenario"] = header.scenario;
  j["seed"] = header.seed;
  j["rig"] = header.rig;
  j["layout"] = header.layout;
  j["paper_mm"] = {header.paper_width_mm, header.paper_height_mm};
  out_json fs = out_json::array();
  for (const TruthFrame& f : frames)
    fs.push_back(frame_json(f));
  j["frames"] = fs;
  return j.dump();
}

GroundTruthFile ground_truth_from_json(std::string_view text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number overflow
    throw std::runtime_error(std::string("gt.json: not JSON: ") + e.what());
  }
  const std::string top = "top level";
  const json& format = field(j, "format", top);
  if (!format.is_string() || format.get<std::string>() != kFormat)
    fail("format", "expected \"" + std::string(kFormat) + "\"");
  GroundTruthFile file;
  auto text_of = [&](const char* key) {
    const json& v = field(j, key, top);
    if (!v.is_string()) fail(key, "expected a string");
    return v.get<std::string>();
  };
  file.header.scenario = text_of("scenario");
  file.header.rig = text_of("rig");
  file.header.layout = text_of("layout");
  const json& seed = field(j, "seed", top);
  if (!seed.is_number_unsigned()) fail("seed", "expected an unsigned integer");
  file.header.seed = seed.get<std::uint32_t>();
  const markers::Point2 paper = vec2(field(j, "paper_mm", top), "paper_mm");
  file.header.paper_width_mm = paper.x;
  file.header.paper_height_mm = paper.y;
  const json& frames = array(field(j, "frames", top), "frames");
  for (std::size_t k = 0; k < frames.size(); ++k) {
    file.frames.push_back(frame_from(frames[k], "frames[" + std::to_string(k) + "]"));
  }
  return file;
}

}  // namespace papertrack::sim
