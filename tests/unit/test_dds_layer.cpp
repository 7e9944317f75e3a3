// The DDS layer over real Cyclone DDS on loopback: round trips of every type, memory semantics,
// partitions, timestamps, the waitset loop, shutdown, configurations, discovery.
// Domain ids 100-129, one per test (tests/support/dds_test.hpp).

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>

#include "papertrack/dds/convert_camera_info.hpp"
#include "papertrack/dds/convert_detections.hpp"
#include "papertrack/dds/convert_paper3d.hpp"
#include "papertrack/dds/convert_robot.hpp"
#include "papertrack/dds/convert_world_state.hpp"
#include "papertrack/dds/discovery.hpp"
#include "papertrack/dds/shutdown.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/dds/waitset.hpp"
#include "support/dds_test.hpp"
#include "support/scratch.hpp"

namespace papertrack::dds {
namespace {

using namespace std::chrono_literals;
using testing::loopback_domain;
using testing::TopicLink;

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Writes `sample` and returns the first sample the reader takes (within 5 s).
template <class T>
Owned<T> round_trip(Participant& a, Participant& b, const T& sample) {
  Topic<T> wt(a), rt(b);
  Writer<T> writer(a, wt);
  Reader<T> reader(b, rt);
  EXPECT_TRUE(writer.wait_for_readers(1, 5s));
  writer.write(sample);
  auto got = reader.take_one(5s);
  EXPECT_TRUE(got.has_value());
  if (!got) return Owned<T>();
  return std::move(got->sample);
}

TEST(DdsLayer, RoundTripOfEveryType) {
  auto domain = loopback_domain(100);
  Participant a(domain, "writer"), b(domain, "reader");

  {
    geometry::CameraIntrinsics in;
    in.fx = 900;
    in.fy = 910;
    in.cx = 640;
    in.cy = 480;
    in.width_px = 1280;
    in.height_px = 960;
    in.distortion.k1 = -0.1;
    const geometry::PinholeCamera cam(
        "cam3", in, geometry::look_at({0.1, 0.2, 1.0}, {0, 0, 0}, {0, 1, 0}), 15.0);
    const auto got = round_trip(a, b, *to_camera_info(cam));
    const auto back = to_camera(*got);
    EXPECT_EQ(back.id(), "cam3");
    EXPECT_EQ(back.intrinsics().fy, 910);
    EXPECT_EQ(back.intrinsics().distortion.k1, -0.1);
    EXPECT_TRUE(back.world_T_camera().isApprox(cam.world_T_camera(), 1e-15));
    EXPECT_EQ(back.frame_rate_hz(), 15.0);
  }
  {
    vision::DetectedMarker m;
    m.id = 7;
    m.center_px = {100.25, 200.5};
    m.quality = 0.75;
    m.dot_count = 2;
    m.dot_storage[0] = {0, 0, {90.5, 180.25}};
    m.dot_storage[1] = {3, 1, {110.5, 220.25}};
    const auto msg = to_paper2d({"cam1", 42, 123456789, 1280, 960, 1.5}, std::span(&m, 1));
    const auto got = round_trip(a, b, *msg);
    EXPECT_EQ(text(got->camera_id), "cam1");
    EXPECT_EQ(got->frame_number, 42u);
    EXPECT_EQ(got->capture_time_ns, 123456789);
    const auto markers = to_detected_markers(*got);
    ASSERT_EQ(markers.size(), 1u);
    EXPECT_EQ(markers[0].id, 7);
    ASSERT_EQ(markers[0].dot_count, 2);
    EXPECT_EQ(markers[0].dot_storage[1].bar, 3);
    EXPECT_EQ(markers[0].dot_storage[1].center_px.y, 220.25);
  }
  {
    models::PaperState s;
    s.kind = models::ModelKind::kPhysics;
    s.updates = 9;
    s.surface.cols = 3;
    s.surface.rows = 2;
    for (int i = 0; i < 6; ++i) {
      s.surface.paper_mm.emplace_back((i % 3) * 105.0, (i / 3) * 297.0);
      s.surface.nodes_m.emplace_back(0.1 * i, 0.2, 0.003 * i);
      s.surface.normals.emplace_back(0, 0, 1);
    }
    s.markers.push_back({5, true, Eigen::Isometry3d(Eigen::Translation3d(0.1, 0.2, 0.3))});
    const auto got = round_trip(a, b, *to_paper3d(s));
    const auto back = to_paper_state(*got);
    EXPECT_EQ(back.kind, models::ModelKind::kPhysics);
    EXPECT_EQ(back.updates, 9u);
    ASSERT_EQ(back.surface.nodes_m.size(), 6u);
    EXPECT_NEAR(back.surface.nodes_m[5].z(), 0.015, 1e-7);
    ASSERT_EQ(back.markers.size(), 1u);
    EXPECT_TRUE(back.markers[0].seen);
    EXPECT_NEAR(back.markers[0].world_T_marker.translation().z(), 0.3, 1e-15);
  }
  {
    sim::WorldState w;
    w.time_s = 2.5;
    w.sheet.cols = 2;
    w.sheet.rows = 2;
    w.sheet.nodes_m = {{0, 0, 0}, {0.21, 0, 0}, {0, 0.297, 0}, {0.21, 0.297, 0.01}};
    w.hands.push_back({{{{0, 0, 0.1}, {0, 0.1, 0.1}, 0.01}}, 140.0});
    const auto got = round_trip(a, b, *to_world_state(w, 17));
    EXPECT_EQ(got->step, 17u);
    const auto back = to_sim_world(*got);
    EXPECT_DOUBLE_EQ(back.time_s, 2.5);
    ASSERT_EQ(back.sheet.nodes_m.size(), 4u);
    EXPECT_EQ(back.sheet.nodes_m[3].z(), 0.01);
    ASSERT_EQ(back.hands.size(), 1u);
    EXPECT_EQ(back.hands[0].parts[0].b_m.y(), 0.1);
  }
  {
    robot::RobotCommand command;
    command.sequence_number = 3;
    command.hands.resize(2);
    command.hands[0].hand = robot::HandSide::kLeft;
    command.hands[1].finger_opening_m = 0.04;
    const auto got = round_trip(a, b, *to_robot_command_msg("arm", command));
    EXPECT_EQ(text(got->robot_id), "arm");
    const auto back = to_robot_command(*got);
    EXPECT_EQ(back.sequence_number, 3u);
    ASSERT_EQ(back.hands.size(), 2u);
    EXPECT_EQ(back.hands[1].finger_opening_m, 0.04);
  }
  {
    robot::RobotState state;
    state.last_command_sequence = 3;
    state.hands.resize(1);
    state.hands[0].moving = true;
    state.hands[0].fingertips.resize(2);
    state.hands[0].fingertips[1].position_m = {0.1, 0.2, 0.3};
    const auto got = to_robot_state(*round_trip(a, b, *to_robot_state_msg("arm", state)));
    EXPECT_EQ(got.last_command_sequence, 3u);
    ASSERT_EQ(got.hands.size(), 1u);
    EXPECT_TRUE(got.hands[0].moving);
    ASSERT_EQ(got.hands[0].fingertips.size(), 2u);
    EXPECT_EQ(got.hands[0].fingertips[1].position_m, Eigen::Vector3d(0.1, 0.2, 0.3));
  }
  {
    robot::TaskState task;
    task.active_path = {"fold", "grasp", "approach"};
    task.leaf_state = "approach";
    task.transitions = 4;
    const auto got = round_trip(a, b, *to_task_state_msg("fold", task));
    EXPECT_EQ(text(got->task_id), "fold");
    const auto back = to_task_state(*got);
    EXPECT_EQ(back.active_path, task.active_path);
    EXPECT_EQ(back.transitions, 4u);
  }
}

TEST(DdsLayer, SerializedTakeGivesWireSizesWithoutDeserializing) {
  TopicLink<Paper2DMsg> link(117);
  ASSERT_TRUE(link.matched());
  const auto layout = markers::SheetLayout::make({});
  std::vector<vision::DetectedMarker> two(2);
  for (std::size_t i = 0; i < two.size(); ++i) {
    two[i].id = layout.markers()[i].id;
    two[i].dot_count = 3;
  }
  link.writer.write(*to_paper2d({"cam0", 1, now_ns(), 640, 480, 1.0}, {}));
  link.writer.write(*to_paper2d({"cam1", 1, now_ns(), 640, 480, 1.0}, two));
  std::vector<std::size_t> sizes;  // one per camera (the stream keeps each camera's newest)
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (sizes.size() < 2 && std::chrono::steady_clock::now() < deadline) {
    link.reader.wait_for_data(100ms);
    link.reader.take_serialized([&](std::size_t bytes, const SampleInfo& info) {
      EXPECT_GT(info.arrival_ns, 0);
      sizes.push_back(bytes);
    });
  }
  ASSERT_EQ(sizes.size(), 2u);
  const auto [small, large] = std::minmax(sizes[0], sizes[1]);
  // Each Marker2D carries at least its centre, bars and 20 dot centres as doubles (400 bytes).
  EXPECT_GE(large - small, 2u * 400u);
  EXPECT_GT(small, 4u);  // the CDR header and more
  // Taken: nothing left for either kind of take.
  EXPECT_EQ(link.reader.take_serialized([](std::size_t, const SampleInfo&) {}), 0u);
  EXPECT_TRUE(link.reader.take_copies().empty());
}

TEST(DdsLayer, LateJoinerGetsTheLatestMemoryStateAtOnce) {
  auto domain = loopback_domain(101);
  Participant a(domain, "modeller");
  Topic<Paper3DMsg> topic(a);
  Writer<Paper3DMsg> writer(a, topic);
  for (std::uint64_t u = 1; u <= 3; ++u) {
    Owned<Paper3DMsg> m;
    m->update_number = u;
    writer.write(*m);
  }
  // A participant that joins after the writes.
  Participant b(domain, "late");
  Topic<Paper3DMsg> rt(b);
  Reader<Paper3DMsg> reader(b, rt);
  const auto start = std::chrono::steady_clock::now();
  auto got = reader.take_one(5s);
  ASSERT_TRUE(got.has_value());
  EXPECT_LT(std::chrono::steady_clock::now() - start, 1s);
  EXPECT_EQ(got->sample->update_number, 3u);  // keep-last 1: only the latest
  std::this_thread::sleep_for(100ms);
  EXPECT_TRUE(reader.take_copies().empty());
}

TEST(DdsLayer, StreamKeepsTheLatestFramePerCamera) {
  TopicLink<Paper2DMsg> link(102);
  Writer<Paper2DMsg>& writer = link.writer;
  Reader<Paper2DMsg>& reader = link.reader;
  ASSERT_TRUE(link.matched());
  for (std::uint64_t f = 1; f <= 3; ++f)
    for (const char* cam : {"cam0", "cam1"}) {
      Owned<Paper2DMsg> m;
      assign(m->camera_id, cam);
      m->frame_number = f;
      writer.write(*m);
    }
  std::this_thread::sleep_for(300ms);
  std::map<std::string, std::uint64_t> frames;
  std::size_t n = 0;
  reader.take_all([&](const Paper2DMsg& m, const SampleInfo&) {
    frames[std::string(text(m.camera_id))] = m.frame_number;
    ++n;
  });
  EXPECT_EQ(n, 2u);
  EXPECT_EQ(frames["cam0"], 3u);
  EXPECT_EQ(frames["cam1"], 3u);
}

TEST(DdsLayer, PartitionsIsolate) {
  auto domain = loopback_domain(103);
  Participant a(domain, "a"), b(domain, "b");
  Topic<TaskStateMsg> wt(a), rt(b);
  Publisher pub(a, {"system1"});
  Subscriber same(b, {"system1"}), other(b, {"system2"});
  Writer<TaskStateMsg> writer(pub, wt);
  Reader<TaskStateMsg> r_same(same, rt), r_other(other, rt);
  ASSERT_TRUE(writer.wait_for_readers(1, 5s));
  Owned<TaskStateMsg> t;
  assign(t->task_id, "x");
  writer.write(*t);
  EXPECT_TRUE(r_same.take_one(5s).has_value());
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(writer.matched_readers(), 1u);
  EXPECT_EQ(r_other.matched_writers(), 0u);
  EXPECT_TRUE(r_other.take_copies().empty());
}

TEST(DdsLayer, SourceTimestampIsTheCaptureTime) {
  TopicLink<Paper2DMsg> link(104);
  Writer<Paper2DMsg>& writer = link.writer;
  Reader<Paper2DMsg>& reader = link.reader;
  ASSERT_TRUE(link.matched());
  Owned<Paper2DMsg> m;
  assign(m->camera_id, "cam0");
  const std::int64_t capture = now_ns() - 5'000'000;  // 5 ms ago
  m->capture_time_ns = capture;
  writer.write(*m, capture);
  ASSERT_TRUE(reader.wait_for_data(5s));
  std::size_t n = reader.take([&](const Paper2DMsg& s, const SampleInfo& info) {
    EXPECT_EQ(info.source_time_ns, capture);
    EXPECT_EQ(s.capture_time_ns, capture);
    EXPECT_GE(info.arrival_ns - capture, 5'000'000);
    EXPECT_NE(info.publication, 0u);
  });
  EXPECT_EQ(n, 1u);
}

TEST(DdsLayer, WaitsetLoopDispatchesOnItsThreadAndStops) {
  TopicLink<RobotStateMsg> link(105);
  Writer<RobotStateMsg>& writer = link.writer;
  Reader<RobotStateMsg>& reader = link.reader;
  ASSERT_TRUE(link.matched());
  WaitsetLoop loop(link.reader_side);
  std::atomic<std::uint64_t> last{0};
  int ticks = 0;
  const auto loop_thread = std::this_thread::get_id();
  loop.on_data(reader, [&](const RobotStateMsg& s, const SampleInfo&) {
    EXPECT_EQ(std::this_thread::get_id(), loop_thread);
    last = s.last_command_sequence;
    if (s.last_command_sequence == 5) loop.stop();
  });
  loop.every(10ms, [&] { ++ticks; });
  std::thread publisher([&] {
    for (std::uint64_t i = 1; i <= 5; ++i) {
      Owned<RobotStateMsg> r;
      assign(r->robot_id, "arm");
      r->last_command_sequence = i;
      writer.write(*r);
      std::this_thread::sleep_for(30ms);
    }
  });
  const bool stopped = loop.run_for(10s);
  publisher.join();
  EXPECT_TRUE(stopped);
  EXPECT_EQ(last.load(), 5u);
  EXPECT_GE(loop.dispatched(), 1u);
  EXPECT_GE(ticks, 5);
  // Stopped stays stopped: a later run returns at once.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(loop.run_for(5s));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
}

TEST(DdsLayer, WaitsetLoopEndsEachBatchOnce) {
  // Samples that wait together are taken in one wake-up, and batch_done follows them once.
  TopicLink<Paper2DMsg> link(116);
  Writer<Paper2DMsg>& writer = link.writer;
  Reader<Paper2DMsg>& reader = link.reader;
  ASSERT_TRUE(link.matched());
  auto publish = [&](const std::vector<std::string>& cameras) {
    for (const auto& camera : cameras) {
      Paper2DHeader header;
      header.camera_id = camera;
      writer.write(*to_paper2d(header, {}));
    }
    ASSERT_EQ(dds_wait_for_acks(writer.handle(), DDS_SECS(5)), DDS_RETCODE_OK);
  };
  publish({"cam0", "cam1", "cam2"});  // waiting before the loop runs: one batch of three

  WaitsetLoop loop(link.reader_side);
  std::vector<std::string> taken;
  std::vector<std::size_t> batches;  // samples taken before each batch_done
  loop.on_data(
      reader,
      [&](const Paper2DMsg& m, const SampleInfo&) { taken.emplace_back(text(m.camera_id)); },
      [&] {
        batches.push_back(taken.size());
        if (batches.size() == 2) loop.stop();
      });
  loop.every(50ms, [&] {
    if (batches.size() == 1 && taken.size() == 3) publish({"cam3"});
  });
  EXPECT_TRUE(loop.run_for(10s));
  EXPECT_EQ(batches, (std::vector<std::size_t>{3, 4}));
  std::sort(taken.begin(), taken.begin() + 3);
  EXPECT_EQ(taken, (std::vector<std::string>{"cam0", "cam1", "cam2", "cam3"}));
}

TEST(DdsLayer, RunForEndsAfterItsDuration) {
  auto domain = loopback_domain(106);
  Participant a(domain, "a");
  WaitsetLoop loop(a);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(loop.run_for(200ms));
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(elapsed, 200ms);
  EXPECT_LT(elapsed, 2s);
}

TEST(DdsLayer, TickLongerThanItsPeriodKeepsTheLoopRunning) {
  // A tick that overruns its period must neither throw (a negative wait) nor starve the loop.
  auto domain = loopback_domain(115);
  Participant a(domain, "a");
  WaitsetLoop loop(a);
  int ticks = 0;
  loop.every(2ms, [&] {
    ++ticks;
    std::this_thread::sleep_for(5ms);
  });
  EXPECT_NO_THROW(loop.run_for(200ms));
  EXPECT_GE(ticks, 10);
}

TEST(DdsLayer, SignalShutdownStopsTheLoop) {
  auto domain = loopback_domain(107);
  Participant a(domain, "a");
  WaitsetLoop loop(a);
  SignalShutdown shutdown(loop);
  std::thread killer([] {
    std::this_thread::sleep_for(100ms);
    std::raise(SIGTERM);
  });
  const bool stopped = loop.run_for(10s);
  killer.join();
  EXPECT_TRUE(stopped);
  EXPECT_TRUE(shutdown.received());
  EXPECT_EQ(shutdown.signal_number(), SIGTERM);
}

TEST(DdsLayer, ConfigurationsAreTheDeployFiles) {
  const auto dir = std::filesystem::path(PAPERTRACK_SOURCE_DIR) / "deploy" / "dds";
  EXPECT_EQ(loopback_config_xml(), read_text(dir / "loopback.xml"));
  EXPECT_EQ(unicast_config_template(), read_text(dir / "multihost-unicast.xml.in"));
  const auto xml =
      render_unicast_config(unicast_config_template(), "127.0.0.1", {"127.0.0.1", "127.0.0.2"});
  EXPECT_NE(xml.find("<NetworkInterface address=\"127.0.0.1\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<Peer address=\"127.0.0.2\"/>"), std::string::npos);
  EXPECT_EQ(xml.find('@'), std::string::npos);
  EXPECT_THROW(render_unicast_config(unicast_config_template(), "", {"127.0.0.1"}), ConfigError);
  EXPECT_THROW(render_unicast_config(unicast_config_template(), "127.0.0.1", {}), ConfigError);
  EXPECT_THROW(render_unicast_config(unicast_config_template(), "1.2.3.4\"/><x", {"a"}),
               ConfigError);
}

TEST(DdsLayer, UnicastConfigurationCarriesSamples) {
  auto domain = std::make_shared<Domain>(DomainConfig::unicast(108, "127.0.0.1", {"127.0.0.1"}));
  Participant a(domain, "a"), b(domain, "b");
  Owned<TaskStateMsg> t;
  assign(t->task_id, "unicast");
  const auto got = round_trip(a, b, *t);
  EXPECT_EQ(text(got->task_id), "unicast");
}

TEST(DdsLayer, ConfigurationFileFromDisk) {
  const auto file = std::filesystem::path(PAPERTRACK_SOURCE_DIR) / "deploy/dds/loopback.xml";
  auto domain = std::make_shared<Domain>(DomainConfig::from_file(109, file));
  Participant a(domain, "a"), b(domain, "b");
  Owned<TaskStateMsg> t;
  assign(t->task_id, "file");
  EXPECT_EQ(text(round_trip(a, b, *t)->task_id), "file");
}

TEST(DdsLayer, BadConfigurationsAreClearErrors) {
  EXPECT_THROW(DomainConfig::loopback(-1), ConfigError);
  EXPECT_THROW(DomainConfig::loopback(kMaxDomainId + 1), ConfigError);
  EXPECT_THROW(DomainConfig::from_file(110, "/nonexistent/papertrack.xml"), ConfigError);
  const auto dir = testing::scratch_dir("config");
  std::ofstream(dir / "bad.xml") << "<CycloneDDS><Domain id=\"any\"><General><Nonsense>1</Nonsense>"
                                    "</General></Domain></CycloneDDS>";
  const auto config = DomainConfig::from_file(110, dir / "bad.xml");
  EXPECT_THROW(Domain{config}, DdsError);
  // One domain per id per process.
  Domain first(DomainConfig::loopback(111));
  try {
    Domain second(DomainConfig::loopback(111));
    ADD_FAILURE() << "a second domain 111 was created";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("exists"), std::string::npos) << e.what();
  }
}

TEST(DdsLayer, ExplicitConfigurationIgnoresTheEnvironment) {
  // A stray CYCLONEDDS_URI must not change where an explicitly configured domain binds.
  ::setenv("CYCLONEDDS_URI", "file:///nonexistent/stray.xml", 1);
  EXPECT_NO_THROW(Domain{DomainConfig::loopback(112)});
  EXPECT_EQ(DomainConfig::resolve(112, std::nullopt).config, "file:///nonexistent/stray.xml");
  ::unsetenv("CYCLONEDDS_URI");
  EXPECT_EQ(DomainConfig::resolve(112, std::nullopt).config, loopback_config_xml());
}

TEST(DdsLayer, DiscoveryListsEndpointsAndProcesses) {
  auto domain = loopback_domain(113);
  Participant a(domain, "capture-test"), b(domain, "monitor-test");
  Topic<Paper2DMsg> topic(a);
  Publisher pub(a, {"lab"});
  Writer<Paper2DMsg> writer(pub, topic);
  Discovery discovery(b);
  SystemSnapshot snap;
  for (int i = 0; i < 100; ++i) {
    snap = discovery.snapshot();
    if (!snap.writers_of("Paper2D").empty()) break;
    std::this_thread::sleep_for(20ms);
  }
  const auto writers = snap.writers_of("Paper2D");
  ASSERT_EQ(writers.size(), 1u);
  EXPECT_EQ(writers[0]->type, papertrack_msg_Paper2D_desc.m_typename);
  EXPECT_EQ(writers[0]->partitions, std::vector<std::string>{"lab"});
  EXPECT_TRUE(writers[0]->reliable);
  EXPECT_FALSE(writers[0]->transient_local);
  const auto* p = snap.participant(writers[0]->participant_guid);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->service, "capture-test");
  EXPECT_EQ(p->pid, ::getpid());
  EXPECT_FALSE(p->hostname.empty());
  EXPECT_FALSE(p->self);
}

TEST(DdsLayer, EntitiesOutliveNothingAndLeakNothing) {
  // Many short-lived entities in any destruction order (ASan reports leaks at exit).
  auto domain = loopback_domain(114);
  for (int i = 0; i < 20; ++i) {
    std::optional<Participant> p(std::in_place, domain, "p");
    Topic<Paper3DMsg> topic(*p);
    Writer<Paper3DMsg> writer(*p, topic);
    Reader<Paper3DMsg> reader(*p, topic);
    p.reset();  // the writer and reader keep the participant alive
    Owned<Paper3DMsg> m;
    resize(m->nodes_m, 300, kMaxNodeCoords);
    writer.write(*m);
    auto got = reader.take_one(2s);
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(elements(got->sample->nodes_m).size(), 300u);
    Owned<Paper3DMsg> moved = std::move(got->sample);
    EXPECT_EQ(elements(moved->nodes_m).size(), 300u);
    EXPECT_EQ(elements(got->sample->nodes_m).size(), 0u);
  }
  EXPECT_THROW(resize(Owned<Paper3DMsg>()->nodes_m, kMaxNodeCoords + 1, kMaxNodeCoords),
               std::length_error);
  Owned<TaskStateMsg> t;
  EXPECT_THROW(assign(t->task_id, std::string(64, 'x')), std::length_error);
  EXPECT_NO_THROW(assign(t->task_id, std::string(63, 'x')));
}

}  // namespace
}  // namespace papertrack::dds
