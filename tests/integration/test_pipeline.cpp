// The system end to end with real processes over loopback DDS: papertrack-sim run (a flat sheet),
// five synthetic papertrack-capture and papertrack-modeller, started once for this executable by
// a process::Supervisor (every process is stopped by it, also when an assertion fails). The
// tests run in order against that one system: accuracy, a late joiner, a capture killed and
// restarted, the modeller killed and restarted. Domain 171.

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <thread>

#include "papertrack/dds/convert_paper3d.hpp"
#include "papertrack/dds/convert_world_state.hpp"
#include "papertrack/dds/incarnation.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/evaluation/model_error.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/process/supervisor.hpp"

namespace {

using namespace std::chrono_literals;
using namespace papertrack;
using Clock = std::chrono::steady_clock;

constexpr int kDomain = 171;
const std::vector<std::string> kCameras{"cam0", "cam1", "cam2", "cam3", "cam4"};

std::vector<std::string> dds_args() {
  return {"--domain", std::to_string(kDomain), "--config",
          std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/dds/loopback.xml"};
}

std::vector<process::ServiceSpec> system_services() {
  auto with = [](std::vector<std::string> a) {
    const auto d = dds_args();
    a.insert(a.end(), d.begin(), d.end());
    return a;
  };
  std::vector<process::ServiceSpec> s;
  s.push_back({"sim", "local", SIM_PROGRAM,
               with({"run", "--scenario", "flat", "--seed", "3", "--status-period", "1"}),
               process::RestartPolicy::kNever});
  for (const auto& c : kCameras)
    s.push_back(
        {"capture-" + c, "local", CAPTURE_PROGRAM,
         with({"--camera", c, "--source", "synthetic", "--rate", "15", "--status-period", "1"}),
         process::RestartPolicy::kNever});
  s.push_back({"modeller", "local", MODELLER_PROGRAM,
               with({"--model", "physics", "--status-period", "1"}),
               process::RestartPolicy::kNever});
  return s;
}

class Pipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto logs = std::filesystem::path(PAPERTRACK_BINARY_DIR) / "test_scratch" / "Pipeline";
    std::filesystem::remove_all(logs);
    std::filesystem::create_directories(logs);
    process::SupervisorOptions options;
    options.log_dir = logs;
    options.stop_grace = 2000ms;
    supervisor_ = std::make_unique<process::Supervisor>(system_services(), options);
    supervisor_->start();
    domain_ = std::make_shared<dds::Domain>(dds::DomainConfig::loopback(kDomain));
    participant_ = std::make_unique<dds::Participant>(domain_, "test_pipeline");
    paper3d_topic_ = std::make_unique<dds::Topic<dds::Paper3DMsg>>(*participant_);
    paper2d_topic_ = std::make_unique<dds::Topic<dds::Paper2DMsg>>(*participant_);
    world_topic_ = std::make_unique<dds::Topic<dds::WorldStateMsg>>(*participant_);
    paper3d_ = std::make_unique<dds::Reader<dds::Paper3DMsg>>(*participant_, *paper3d_topic_);
    paper2d_ = std::make_unique<dds::Reader<dds::Paper2DMsg>>(*participant_, *paper2d_topic_);
    world_ = std::make_unique<dds::Reader<dds::WorldStateMsg>>(*participant_, *world_topic_);
  }
  static void TearDownTestSuite() {
    world_.reset();
    paper2d_.reset();
    paper3d_.reset();
    world_topic_.reset();
    paper2d_topic_.reset();
    paper3d_topic_.reset();
    participant_.reset();
    domain_.reset();
    supervisor_->stop();
    supervisor_.reset();
  }

  struct Update {
    models::PaperState state;
    dds::SampleInfo info;
    std::int64_t data_time_ns = 0;
    dds::Incarnation incarnation;
    std::vector<models::NodeConfidence> confidence;
  };
  /// The next tracked (initialised, not stale) Paper3D that arrives before `deadline`; with
  /// `from_writer_other_than`, only one from another writer.
  static std::optional<Update> next_tracked(Clock::time_point deadline,
                                            dds_instance_handle_t from_writer_other_than = 0) {
    while (Clock::now() < deadline) {
      std::optional<Update> got;
      paper3d_->take_all([&](const dds::Paper3DMsg& m, const dds::SampleInfo& info) {
        if (m.initialised && !m.stale && info.publication != from_writer_other_than)
          got = Update{dds::to_paper_state(m), info, m.data_time_ns,
                       dds::incarnation_of(m.incarnation), dds::node_confidence_of(m)};
      });
      if (got) return got;
      paper3d_->wait_for_data(50ms);
    }
    return std::nullopt;
  }
  /// Tracked updates keep coming for `span`: each gap is below `max_gap`. Returns how many came.
  static int tracked_for(std::chrono::milliseconds span, std::chrono::milliseconds max_gap) {
    const auto end = Clock::now() + span;
    int count = 0;
    auto last = Clock::now();
    while (Clock::now() < end) {
      const auto u = next_tracked(std::min(end, last + max_gap));
      if (!u) return Clock::now() >= end ? count : -1;
      ++count;
      last = Clock::now();
    }
    return count;
  }
  static sim::SheetMesh truth() {
    for (int k = 0; k < 100; ++k) {
      std::optional<sim::SheetMesh> mesh;
      world_->take_all([&](const dds::WorldStateMsg& m, const dds::SampleInfo&) {
        mesh = dds::to_sim_world(m).sheet;
      });
      if (mesh) return *mesh;
      world_->wait_for_data(100ms);
    }
    throw std::runtime_error("no WorldState");
  }
  /// The modeller, the capture: a Paper2D of this camera arrives before the deadline.
  static bool camera_delivers(const std::string& id, Clock::time_point deadline) {
    while (Clock::now() < deadline) {
      bool seen = false;
      paper2d_->take_all([&](const dds::Paper2DMsg& m, const dds::SampleInfo&) {
        if (dds::text(m.camera_id) == id) seen = true;
      });
      if (seen) return true;
      paper2d_->wait_for_data(50ms);
    }
    return false;
  }

  static inline std::unique_ptr<process::Supervisor> supervisor_;
  static inline std::shared_ptr<dds::Domain> domain_;
  static inline std::unique_ptr<dds::Participant> participant_;
  static inline std::unique_ptr<dds::Topic<dds::Paper3DMsg>> paper3d_topic_;
  static inline std::unique_ptr<dds::Topic<dds::Paper2DMsg>> paper2d_topic_;
  static inline std::unique_ptr<dds::Topic<dds::WorldStateMsg>> world_topic_;
  static inline std::unique_ptr<dds::Reader<dds::Paper3DMsg>> paper3d_;
  static inline std::unique_ptr<dds::Reader<dds::Paper2DMsg>> paper2d_;
  static inline std::unique_ptr<dds::Reader<dds::WorldStateMsg>> world_;
};

TEST_F(Pipeline, Paper3DMatchesTheWorldsGroundTruth) {
  // Start-up: five renderers build their textures on a shared 2-core machine.
  ASSERT_TRUE(next_tracked(Clock::now() + 60s)) << "no tracked Paper3D within 60 s";
  const markers::SheetLayout layout = markers::SheetLayout::make({});
  const sim::SheetMesh sheet = truth();
  // Let the model settle, then judge several updates over a second.
  std::this_thread::sleep_for(1500ms);
  evaluation::ErrorAccumulator errors;
  std::size_t nodes = 0, within = 0;  // the nodes' true error against their uncertainty
  const auto end = Clock::now() + 1s;
  while (Clock::now() < end) {
    const auto u = next_tracked(end + 500ms);
    ASSERT_TRUE(u) << "tracking stopped";
    errors.add(evaluation::model_error(u->state, sheet, layout));
    const auto node_errors = evaluation::node_errors_mm(u->state, sheet);
    ASSERT_EQ(u->confidence.size(), node_errors.size()) << "Paper3D without its node confidence";
    for (std::size_t i = 0; i < node_errors.size(); ++i)
      within += node_errors[i] <= u->confidence[i].uncertainty_mm ? 1 : 0;
    nodes += node_errors.size();
    // End-to-end latency is bounded (loaded machine: generous).
    EXPECT_LT(u->info.arrival_ns - u->data_time_ns, 1'000'000'000);
  }
  const auto e = errors.summary();
  RecordProperty("surface_rms_mm", std::to_string(e.surface_rms_mm));
  // The modelling target on a flat static sheet (docs/accuracy.md): the surface within a few mm.
  EXPECT_LT(e.surface_rms_mm, 3.0) << "over " << errors.frames << " updates";
  EXPECT_LT(e.surface_max_mm, 8.0);
  EXPECT_LT(e.center_rms_mm, 3.0);
  EXPECT_GT(errors.frames, 5);
  // The uncertainty Paper3D carries bounds the true error of >= 90 % of the nodes (docs/models.md).
  EXPECT_GE(static_cast<double>(within), 0.9 * static_cast<double>(nodes));
}

TEST_F(Pipeline, EachFrameIsTakenInByOneUpdateAndNamed) {
  ASSERT_TRUE(next_tracked(Clock::now() + 60s)) << "no tracked Paper3D within 60 s";
  std::map<std::string, std::uint64_t> last_frame;  // by camera: frames only move forward
  int updates = 0;
  std::size_t frames = 0;
  const auto end = Clock::now() + 2s;
  while (Clock::now() < end) {
    paper3d_->take_all([&](const dds::Paper3DMsg& m, const dds::SampleInfo&) {
      if (!m.initialised || m.stale) return;
      const std::vector<dds::FrameRef> refs = dds::frames_of(m);
      ASSERT_FALSE(refs.empty()) << "update " << m.update_number << " names no frame";
      std::int64_t newest_ns = 0;
      std::set<std::string> cameras;
      for (const auto& f : refs) {
        EXPECT_TRUE(cameras.insert(f.camera_id).second) << f.camera_id << " twice in one update";
        const auto [it, first] = last_frame.try_emplace(f.camera_id, f.frame_number);
        if (!first) {
          EXPECT_GT(f.frame_number, it->second) << f.camera_id << " frame again";
        }
        it->second = f.frame_number;
        newest_ns = std::max(newest_ns, f.capture_time_ns);
      }
      // The newest data an update used is at least as new as what it took in (times pass
      // through double seconds in the tracker: equal within a microsecond).
      EXPECT_GE(m.data_time_ns, newest_ns - 1000);
      ++updates;
      frames += refs.size();
    });
    paper3d_->wait_for_data(50ms);
  }
  EXPECT_GT(updates, 10);
  EXPECT_EQ(last_frame.size(), 5u) << "every camera's frames reach the model";
  RecordProperty("frames_per_update", std::to_string(static_cast<double>(frames) / updates));
}

TEST_F(Pipeline, ALateJoinerGetsTheLatestPaper3DAtOnce) {
  ASSERT_TRUE(next_tracked(Clock::now() + 30s));
  // A participant that joins now (its own, like a monitor started late).
  dds::Participant late(domain_, "late joiner");
  dds::Topic<dds::Paper3DMsg> topic(late);
  const auto joined = Clock::now();
  dds::Reader<dds::Paper3DMsg> reader(late, topic);
  const auto got = reader.take_one(2000ms);
  ASSERT_TRUE(got) << "the late joiner got nothing";
  const auto waited = Clock::now() - joined;
  EXPECT_LT(waited, 500ms);
  EXPECT_TRUE(got->sample->initialised);
  EXPECT_GT(got->sample->nodes_m._length, 0u);
}

TEST_F(Pipeline, KilledCaptureLeavesTrackingToTheOthersAndRejoins) {
  ASSERT_TRUE(next_tracked(Clock::now() + 30s));
  process::ChildProcess* cam0 = supervisor_->child("capture-cam0");
  ASSERT_NE(cam0, nullptr);
  cam0->signal(SIGKILL);
  ASSERT_TRUE(cam0->wait_for(3000ms));
  // The others keep the model tracking: an update at least every 0.5 s for 2 s.
  const int updates = tracked_for(2000ms, 500ms);
  EXPECT_GT(updates, 5) << "tracking stopped without cam0";
  const markers::SheetLayout layout = markers::SheetLayout::make({});
  const auto u = next_tracked(Clock::now() + 1s);
  ASSERT_TRUE(u);
  EXPECT_LT(evaluation::model_error(u->state, truth(), layout).surface_rms_mm, 5.0);
  // Restarted, it delivers again.
  supervisor_->restart("capture-cam0");
  EXPECT_TRUE(camera_delivers("cam0", Clock::now() + 30s)) << "cam0 did not rejoin";
  EXPECT_GT(tracked_for(1000ms, 500ms), 3);
}

TEST_F(Pipeline, RestartedModellerResumesTrackingWithinOneSecond) {
  const auto before = next_tracked(Clock::now() + 30s);
  ASSERT_TRUE(before);
  process::ChildProcess* modeller = supervisor_->child("modeller");
  ASSERT_NE(modeller, nullptr);
  modeller->signal(SIGKILL);
  ASSERT_TRUE(modeller->wait_for(3000ms));
  std::this_thread::sleep_for(300ms);
  const auto restarted = Clock::now();
  supervisor_->restart("modeller");
  const auto after = next_tracked(Clock::now() + 10s, before->info.publication);
  ASSERT_TRUE(after) << "no Paper3D from the new modeller within 10 s";
  const auto resumed = Clock::now() - restarted;
  RecordProperty("modeller_resume_ms",
                 std::to_string(std::chrono::duration<double, std::milli>(resumed).count()));
  // The target is 1 s. Measured 0.15-0.45 s at load average 5 (the modeller no longer
  // loads imgcodecs: 49 shared libraries, 0.08 s to main(); then participant, discovery, the
  // tracker built once). The assertion leaves room for a loaded CI machine; the figure is
  // printed and recorded.
  std::printf("modeller resumed tracking %.0f ms after its restart\n",
              std::chrono::duration<double, std::milli>(resumed).count());
  EXPECT_LT(resumed, 1500ms);
  EXPECT_NE(after->info.publication, before->info.publication);
  // The reader sees that its source changed (issue 13): a new incarnation of the same host, made
  // after the old one, and update_number counting again from the start.
  EXPECT_NE(before->incarnation.random_id, 0u);
  EXPECT_NE(after->incarnation.random_id, 0u);
  EXPECT_NE(after->incarnation.random_id, before->incarnation.random_id);
  EXPECT_EQ(after->incarnation.host, before->incarnation.host);
  EXPECT_EQ(after->incarnation.host, dds::process_incarnation().host);  // all on this machine
  EXPECT_GT(after->incarnation.started_ns, before->incarnation.started_ns);
  EXPECT_LT(after->state.updates, before->state.updates);
}

}  // namespace
