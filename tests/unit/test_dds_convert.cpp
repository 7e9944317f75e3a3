// Conversions between generated structs and library types, validation of received Paper2D,
// and JSON of messages. No DDS traffic (ids 130-139 reserved, unused).

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <span>

#include "papertrack/dds/convert_camera_info.hpp"
#include "papertrack/dds/convert_detections.hpp"
#include "papertrack/dds/convert_paper3d.hpp"
#include "papertrack/dds/convert_robot.hpp"
#include "papertrack/dds/convert_world_state.hpp"
#include "papertrack/dds/incarnation.hpp"
#include "papertrack/dds/message_json.hpp"
#include "papertrack/dds/paper2d.hpp"
#include "papertrack/models/surface_grid.hpp"

namespace papertrack::dds {
namespace {

// A detection of a layout marker with all its dots, at made-up pixels inside a 1280x960 image.
vision::DetectedMarker detection_of(const markers::PlacedMarker& p, double quality = 0.9) {
  vision::DetectedMarker d;
  d.id = p.id;
  d.code = p.code;
  d.quality = quality;
  d.center_px = {p.center_mm.x * 4, p.center_mm.y * 3};
  for (int b = 0; b < markers::kBarCount; ++b)
    d.bars_px[b] = {d.center_px.x, d.center_px.y + b};
  for (const auto& dot : p.dots) {
    d.dot_storage[d.dot_count++] = {dot.bar, dot.index, {dot.center_mm.x * 4, dot.center_mm.y * 3}};
  }
  return d;
}

const markers::SheetLayout& layout() {
  static const auto l = markers::SheetLayout::make({});
  return l;
}

Owned<Paper2DMsg> frame_of(std::span<const vision::DetectedMarker> ms) {
  return to_paper2d({"cam0", 1, 1000, 1280, 960, 2.0}, ms);
}

TEST(DdsConvert, CameraInfoRoundTrip) {
  geometry::CameraIntrinsics in;
  in.fx = 1000;
  in.fy = 1001;
  in.cx = 639.5;
  in.cy = 479.5;
  in.skew = 0.5;
  in.width_px = 1280;
  in.height_px = 960;
  in.distortion = {-0.2, 0.05, 0.001, -0.002, 0.01};
  const geometry::PinholeCamera cam("cam4", in,
                                    geometry::look_at({0.5, -0.3, 1.2}, {0, 0, 0}, {0, 1, 0}), 30);
  const auto msg = to_camera_info(cam);
  const auto back = to_camera(*msg);
  EXPECT_EQ(back.id(), "cam4");
  EXPECT_EQ(back.intrinsics().camera_matrix(), cam.intrinsics().camera_matrix());
  EXPECT_EQ(back.intrinsics().distortion.p2, -0.002);
  EXPECT_EQ(back.intrinsics().distortion.k3, 0.01);
  EXPECT_EQ(back.width_px(), 1280);
  EXPECT_TRUE(back.world_T_camera().isApprox(cam.world_T_camera(), 1e-15));
  // A calibration the camera model refuses is an exception, not a camera.
  auto bad = to_camera_info(cam);
  bad->camera_matrix[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(to_camera(*bad), std::invalid_argument);
}

TEST(DdsConvert, Paper2DRoundTripOfAWholeSheet) {
  std::vector<vision::DetectedMarker> ms;
  for (const auto& p : layout().markers())
    ms.push_back(detection_of(p));
  ms[3].face = markers::Face::kBack;
  const auto msg = frame_of(ms);
  const auto h = header_of(*msg);
  EXPECT_EQ(h.camera_id, "cam0");
  EXPECT_EQ(h.width_px, 1280);
  EXPECT_EQ(h.detect_duration_ms, 2.0);
  const auto back = to_detected_markers(*msg);
  ASSERT_EQ(back.size(), ms.size());
  for (std::size_t i = 0; i < ms.size(); ++i) {
    EXPECT_EQ(back[i].id, ms[i].id);
    EXPECT_EQ(back[i].code, ms[i].code);
    EXPECT_EQ(back[i].face, ms[i].face);
    EXPECT_EQ(back[i].center_px.x, ms[i].center_px.x);
    EXPECT_EQ(back[i].bars_px[2].y, ms[i].bars_px[2].y);
    ASSERT_EQ(back[i].dot_count, ms[i].dot_count);
    for (int j = 0; j < ms[i].dot_count; ++j) {
      EXPECT_EQ(back[i].dot_storage[j].bar, ms[i].dot_storage[j].bar);
      EXPECT_EQ(back[i].dot_storage[j].index, ms[i].dot_storage[j].index);
      EXPECT_EQ(back[i].dot_storage[j].center_px.y, ms[i].dot_storage[j].center_px.y);
    }
  }
  Paper2DValidator validator(layout(), {"cam0"});
  EXPECT_EQ(validator.check(*msg), std::nullopt);
}

TEST(DdsConvert, Paper2DKeepsTheBestMarkersWithinItsBound) {
  std::vector<vision::DetectedMarker> ms;
  for (std::size_t i = 0; i < kMaxMarkers + 6; ++i) {
    auto d = detection_of(layout().markers()[i % layout().markers().size()]);
    d.quality = (i % 10 == 0) ? 0.01 : 0.5;  // 7 poor ones, of which 6 must go
    ms.push_back(d);
  }
  const auto msg = frame_of(ms);
  const auto kept = elements(msg->markers);
  ASSERT_EQ(kept.size(), kMaxMarkers);
  int poor = 0;
  for (const auto& m : kept)
    poor += m.quality < 0.1f;
  EXPECT_EQ(poor, 1);
  EXPECT_THROW(to_paper2d({std::string(64, 'c'), 0, 0, 1, 1, 0}, {}), std::length_error);
}

TEST(DdsConvert, PaperStateRoundTrip) {
  models::PaperState s;
  s.kind = models::ModelKind::kIsometric;
  s.initialised = true;
  s.stale = false;
  s.face_up = markers::Face::kBack;
  s.updates = 77;
  s.data_time_s = 1700000000.123456;
  s.residual_rms_m = 0.0012;
  s.update_duration_s = 0.004;
  s.world_T_sheet = Eigen::Translation3d(0.1, 0.2, 0.0) *
                    Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized());
  auto& g = s.surface;
  g.cols = 21;
  g.rows = 25;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      g.paper_mm.emplace_back(c * 210.0 / 20, r * 297.0 / 24);
      g.nodes_m.emplace_back(c * 0.0105, r * 0.012375, 0.001 * std::sin(c + r));
      g.normals.push_back(Eigen::Vector3d(0.1, 0.0, 1.0).normalized());
    }
  for (const auto& p : layout().markers())
    s.markers.push_back(
        {p.id, p.id % 2 == 0, Eigen::Isometry3d(Eigen::Translation3d(p.center_mm.x / 1e3, 0, 0))});
  const auto msg = to_paper3d(s);
  const auto back = to_paper_state(*msg);
  EXPECT_EQ(back.kind, s.kind);
  EXPECT_TRUE(back.initialised);
  EXPECT_FALSE(back.stale);
  EXPECT_EQ(back.face_up, markers::Face::kBack);
  EXPECT_EQ(back.updates, 77u);
  EXPECT_NEAR(back.data_time_s, s.data_time_s, 1e-6);
  EXPECT_TRUE(back.world_T_sheet.isApprox(s.world_T_sheet, 1e-15));
  ASSERT_EQ(back.surface.cols, 21);
  ASSERT_EQ(back.surface.nodes_m.size(), g.nodes_m.size());
  for (std::size_t i = 0; i < g.nodes_m.size(); ++i) {
    EXPECT_LT((back.surface.nodes_m[i] - g.nodes_m[i]).norm(), 1e-7);  // float on the wire
    EXPECT_LT((back.surface.paper_mm[i] - g.paper_mm[i]).norm(), 1e-9);
    EXPECT_LT((back.surface.normals[i] - g.normals[i]).norm(), 1e-7);
  }
  ASSERT_EQ(back.markers.size(), s.markers.size());
  EXPECT_EQ(back.markers[1].seen, s.markers[1].seen);
  EXPECT_EQ(back.markers[4].id, s.markers[4].id);
  EXPECT_EQ(back.residual_rms_m, 0.0012);
  EXPECT_FALSE(why_malformed(*msg).has_value()) << *why_malformed(*msg);
  // What the task controller refuses to act on.
  const auto reason = [&](auto edit) {
    auto bad = to_paper3d(s);
    edit(*bad);
    return why_malformed(*bad).value_or("");
  };
  const float nanf = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(reason([](Paper3DMsg& m) { m.world_T_sheet.translation_m[1] = INFINITY; }),
            "world_T_sheet is not finite");
  EXPECT_EQ(reason([&](Paper3DMsg& m) { elements(m.nodes_m)[7] = nanf; }), "a node is not finite");
  EXPECT_EQ(reason([&](Paper3DMsg& m) { elements(m.normals)[0] = nanf; }),
            "a normal is not finite");
  EXPECT_EQ(reason([](Paper3DMsg& m) { m.grid_rows = 24; }),
            "1575 node and 1575 normal coordinates for a 21 x 24 grid");
  EXPECT_EQ(reason([](Paper3DMsg& m) { m.paper_width_mm = 0; }), "paper size is not positive");
  EXPECT_EQ(reason([](Paper3DMsg& m) {
              elements(m.markers)[2].world_T_marker.rotation[4] = std::nan("");
            }),
            "marker " + std::to_string(elements(msg->markers)[2].id) + "'s pose is not finite");
  // A grid whose node count is not cols x rows is refused.
  g.nodes_m.pop_back();
  EXPECT_THROW(to_paper3d(s), std::invalid_argument);
}

TEST(DdsConvert, Paper3DCarriesEachNodesConfidence) {
  models::PaperState s;
  s.surface = models::make_paper_grid(markers::SheetSpec{}, 22, 30);  // 10 mm apart
  for (const auto& p : layout().markers())
    s.markers.push_back({p.id, s.markers.size() < 3, Eigen::Isometry3d::Identity()});
  const auto confidence = models::node_confidence(s, layout());
  ASSERT_EQ(confidence.size(), 660u);
  const auto msg = to_paper3d(s, {}, confidence);
  EXPECT_FALSE(why_malformed(*msg).has_value()) << *why_malformed(*msg);
  const auto back = node_confidence_of(*msg);
  ASSERT_EQ(back.size(), confidence.size());
  std::set<models::NodeSupport> kinds;
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].support, confidence[i].support) << i;
    EXPECT_FLOAT_EQ(static_cast<float>(back[i].uncertainty_mm),
                    static_cast<float>(confidence[i].uncertainty_mm))
        << i;  // single precision on the wire
    kinds.insert(back[i].support);
  }
  EXPECT_GE(kinds.size(), 2u);  // three seen markers in a corner: not all nodes alike
  // A writer that does not say: nothing, and nothing wrong with it.
  const auto unsaid = to_paper3d(s);
  EXPECT_TRUE(node_confidence_of(*unsaid).empty());
  EXPECT_FALSE(why_malformed(*unsaid).has_value());
  // Neither empty nor one per node: refused at both ends.
  EXPECT_THROW(to_paper3d(s, {}, std::span(confidence).first(5)), std::invalid_argument);
  const auto reason = [&](auto edit) {
    auto bad = to_paper3d(s, {}, confidence);
    edit(*bad);
    return why_malformed(*bad).value_or("");
  };
  EXPECT_EQ(reason([](Paper3DMsg& m) { m.node_uncertainty_mm._length = 11; }),
            "660 node supports and 11 uncertainties for 660 nodes");
  EXPECT_EQ(reason([](Paper3DMsg& m) {
              const std::int32_t bad = 7;  // stored as a hostile writer would, never loaded
              std::memcpy(&elements(m.node_support)[3], &bad, sizeof bad);
            }),
            "unknown node support 7");
  EXPECT_EQ(reason([](Paper3DMsg& m) { elements(m.node_uncertainty_mm)[0] = -1.0f; }),
            "a node uncertainty is negative or NaN");
  // No marker seen: every node's uncertainty is infinite, which is a valid thing to say.
  for (auto& m : s.markers)
    m.seen = false;
  const auto blind = to_paper3d(s, {}, models::node_confidence(s, layout()));
  EXPECT_FALSE(why_malformed(*blind).has_value());
  EXPECT_TRUE(std::isinf(node_confidence_of(*blind).front().uncertainty_mm));
}

TEST(DdsConvert, MalformedPaper3DGivesNoGrid) {
  Owned<Paper3DMsg> m;
  m->grid_cols = 10;
  m->grid_rows = 10;
  resize(m->nodes_m, 150, kMaxNodeCoords);  // 50 nodes, fewer than 100
  resize(m->normals, 150, kMaxNodeCoords);
  const auto s = to_paper_state(*m);
  EXPECT_EQ(s.surface.cols, 0);
  EXPECT_TRUE(s.surface.nodes_m.empty());
}

TEST(DdsConvert, ValidationDropsMalformedSamplesWithCountedReasons) {
  Paper2DValidator validator(layout(), {"cam0", "cam1"});
  DropCounter counter;
  const auto good = detection_of(layout().markers()[0]);
  auto make = [&](auto edit) {
    auto msg = frame_of(std::span(&good, 1));
    edit(*msg);
    return msg;
  };
  auto first = [](Paper2DMsg& m) -> papertrack_msg_Marker2D& { return elements(m.markers)[0]; };
  const double nan = std::numeric_limits<double>::quiet_NaN();

  struct Case {
    const char* what;
    Owned<Paper2DMsg> msg;
    DropReason reason;
  };
  std::vector<Case> cases;
  cases.push_back({"unknown camera", make([](Paper2DMsg& m) { assign(m.camera_id, "cam9"); }),
                   DropReason::kUnknownCamera});
  cases.push_back(
      {"zero width", make([](Paper2DMsg& m) { m.width_px = 0; }), DropReason::kBadImageSize});
  cases.push_back({"NaN centre", make([&](Paper2DMsg& m) { first(m).center_px[0] = nan; }),
                   DropReason::kNonFinite});
  cases.push_back({"NaN dot", make([&](Paper2DMsg& m) { first(m).dot_center_px[1] = nan; }),
                   DropReason::kNonFinite});
  cases.push_back({"inf quality", make([&](Paper2DMsg& m) {
                     first(m).quality = std::numeric_limits<float>::infinity();
                   }),
                   DropReason::kNonFinite});
  cases.push_back(
      {"unknown id", make([&](Paper2DMsg& m) { first(m).id = 1; }), DropReason::kUnknownMarker});
  cases.push_back({"duplicate", make([&](Paper2DMsg& m) {
                     const auto one = first(m);
                     auto ms = resize(m.markers, 2, kMaxMarkers);  // frees the old dots
                     ms[0] = one;

                     ms[1] = ms[0];
                   }),
                   DropReason::kDuplicateMarker});
  cases.push_back({"too many dots", make([&](Paper2DMsg& m) {
                     auto& mk = first(m);
                     mk.dot_bar[mk.dot_count] = mk.dot_bar[0];
                     mk.dot_index[mk.dot_count] = mk.dot_index[0];
                     ++mk.dot_count;
                   }),
                   DropReason::kTooManyDots});
  cases.push_back(
      {"bad bar", make([&](Paper2DMsg& m) { first(m).dot_bar[0] = 4; }), DropReason::kBadDot});
  cases.push_back({"index beyond the bar", make([&](Paper2DMsg& m) {
                     auto& mk = first(m);
                     mk.dot_index[0] = static_cast<std::uint8_t>(
                         layout().markers()[0].code.counts[mk.dot_bar[0]]);
                   }),
                   DropReason::kBadDot});
  cases.push_back({"dot twice", make([&](Paper2DMsg& m) {
                     auto& mk = first(m);
                     mk.dot_bar[1] = mk.dot_bar[0];
                     mk.dot_index[1] = mk.dot_index[0];
                   }),
                   DropReason::kBadDot});
  cases.push_back({"outside", make([&](Paper2DMsg& m) { first(m).center_px[0] = 5000; }),
                   DropReason::kOutsideImage});
  // A face no enumerator has, as a hostile writer would put on the wire (stored, never loaded as
  // the enum, which would be undefined behaviour).
  cases.push_back({"unknown face", make([&](Paper2DMsg& m) {
                     const std::int32_t bad = 7;
                     std::memcpy(&first(m).face, &bad, sizeof bad);
                   }),
                   DropReason::kBadFace});

  for (const auto& c : cases) {
    EXPECT_EQ(validator.check(*c.msg), c.reason) << c.what;
    EXPECT_FALSE(validator.accept(*c.msg, counter)) << c.what;
  }
  EXPECT_TRUE(validator.accept(*frame_of(std::span(&good, 1)), counter));
  EXPECT_EQ(counter.total(), cases.size());
  EXPECT_EQ(counter.count(DropReason::kNonFinite), 3u);
  EXPECT_EQ(counter.count(DropReason::kBadDot), 3u);
  EXPECT_EQ(counter.count(DropReason::kUnknownMarker), 1u);
  EXPECT_NE(counter.summary().find("non_finite=3"), std::string::npos) << counter.summary();
  EXPECT_EQ(DropCounter().summary(), "none");
  // Without a camera list every camera is accepted.
  EXPECT_EQ(Paper2DValidator(layout()).check(*cases[0].msg), std::nullopt);
}

TEST(DdsConvert, WorldStateRoundTrip) {
  sim::WorldState w;
  w.time_s = 12.25;
  w.table_grey = 80;
  w.sheet.cols = 3;
  w.sheet.rows = 3;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i)
      w.sheet.nodes_m.emplace_back(i * 0.105, j * 0.1485, 0.01 * i * j);
  w.hands.push_back(
      {{{{0, 0, 0.1}, {0, 0.1, 0.1}, 0.01}, {{0, 0.1, 0.1}, {0, 0.2, 0.1}, 0.008}}, 150});
  w.hands.push_back({{{{0.2, 0, 0.1}, {0.2, 0.1, 0.1}, 0.02}}, 120});
  robot::HandState hand;
  hand.hand = robot::HandSide::kRight;
  hand.finger_opening_m = 0.03;
  hand.fingertips.resize(3);
  const auto msg = to_world_state(w, 5, std::span(&hand, 1));
  const auto paper = elements(msg->sheet_paper_mm);
  ASSERT_EQ(paper.size(), 18u);
  EXPECT_FLOAT_EQ(paper[16], 210.0f);
  EXPECT_FLOAT_EQ(paper[17], 297.0f);
  EXPECT_EQ(elements(msg->sheet_world_m).size(), 27u);
  ASSERT_EQ(elements(msg->robot_hands).size(), 1u);
  EXPECT_EQ(elements(msg->robot_hands)[0].hand, 1);
  EXPECT_EQ(elements(msg->robot_hands)[0].finger_opening_m, 0.03);
  EXPECT_EQ(elements(elements(msg->robot_hands)[0].fingertips).size(), 3u);
  const auto back = to_sim_world(*msg);
  EXPECT_EQ(back.time_s, 12.25);
  EXPECT_EQ(back.table_grey, 80);
  EXPECT_EQ(back.sheet.nodes_m, w.sheet.nodes_m);
  ASSERT_EQ(back.hands.size(), 2u);
  EXPECT_EQ(back.hands[0].parts.size(), 2u);
  EXPECT_EQ(back.hands[1].parts[0].radius_m, 0.02);
  EXPECT_EQ(back.hands[1].grey, 120);
}

TEST(DdsConvert, JsonOfMessages) {
  const auto good = detection_of(layout().markers()[2]);
  const auto msg = frame_of(std::span(&good, 1));
  const auto j = to_json(*msg);
  EXPECT_EQ(j["camera_id"], "cam0");
  EXPECT_EQ(j["markers"][0]["id"], good.id);
  EXPECT_EQ(j["markers"][0]["dots"].size(), static_cast<std::size_t>(good.dot_count));
  EXPECT_EQ(key_of(*msg), "cam0");
  Owned<TaskStateMsg> t;
  auto path = resize(t->active_path, 2, kMaxTaskDepth);
  assign(path[0], "a");
  assign(path[1], "b");
  assign(t->leaf_state, "b");
  t->outcome = papertrack_msg_TASK_FAILED;
  const auto task = to_json(*t);
  EXPECT_EQ(task["active_path"], nlohmann::json::array({"a", "b"}));
  EXPECT_EQ(task["leaf_state"], "b");
  EXPECT_EQ(task["outcome"], "failed");
}

TEST(DdsConvert, StateMessagesNameThisProcesssIncarnation) {
  const Incarnation& self = process_incarnation();
  EXPECT_NE(self.random_id, 0u);
  EXPECT_FALSE(self.host.empty());
  EXPECT_GT(self.started_ns, 0);
  EXPECT_EQ(&process_incarnation(), &self);  // made once per process
  models::PaperState state;
  state.surface = models::make_paper_grid(markers::SheetSpec{}, 3, 3);
  const auto paper3d = to_paper3d(state);
  EXPECT_EQ(incarnation_of(paper3d->incarnation), self);
  EXPECT_EQ(incarnation_of(to_robot_state_msg("arm", robot::RobotState{})->incarnation), self);
  robot::TaskState task;
  task.active_path = {"root"};
  task.leaf_state = "root";
  EXPECT_EQ(incarnation_of(to_task_state_msg("t", task)->incarnation), self);
  // The JSON carries the 64-bit id as a string (exact in any JSON reader).
  EXPECT_EQ(to_json(*paper3d)["incarnation"]["random_id"], std::to_string(self.random_id));
  EXPECT_EQ(to_json(*paper3d)["incarnation"]["host"], self.host);
}

}  // namespace
}  // namespace papertrack::dds
