// Types that grow (issue 13): the topic types are @appendable, so that a process built from the
// previous IDL (another PC, not updated) and one built from today's exchange Paper3D both ways.
// The older side is a real process of its own, paper3d_v1_peer, built from
// tests/integration/paper3d_v1/papertrack_paper3d_v1.idl (the same type name without the members
// added since); this side is the project's DDS layer with idl/. Over loopback DDS
// (deploy/dds/loopback.xml). Domain 230: one test for both directions, one after the other.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "papertrack/dds/convert_paper3d.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/models/surface_grid.hpp"
#include "papertrack/process/child_process.hpp"
#include "support/scratch.hpp"

namespace papertrack {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

const std::string kLoopback = std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/dds/loopback.xml";

process::ChildProcess start_peer(const std::string& mode, int domain, const fs::path& dir,
                                 std::vector<std::string> extra = {}) {
  process::SpawnOptions options;
  options.argv = {PEER_PROGRAM, mode, "--domain", std::to_string(domain), "--config", kLoopback};
  options.argv.insert(options.argv.end(), extra.begin(), extra.end());
  options.stdout_path = dir / "peer.log";
  options.stderr_path = dir / "peer.err";
  return process::ChildProcess::spawn(options);
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

constexpr int kDomain = 230;

void new_reader_reads_an_old_writer() {
  const fs::path dir = testing::scratch_dir("old_writer");
  auto participant = dds::Participant::create(dds::DomainConfig::loopback(kDomain), "new reader");
  dds::Topic<dds::Paper3DMsg> topic(participant);
  dds::Reader<dds::Paper3DMsg> reader(participant, topic);
  auto peer = start_peer("write", kDomain, dir, {"--duration", "20"});

  const auto got = reader.take_one(15000ms);
  ASSERT_TRUE(got) << "no Paper3D from the old writer: " << read_text(dir / "peer.err");
  const dds::Paper3DMsg& m = *got->sample;
  // The members both types have arrive intact ...
  EXPECT_GE(m.update_number, 1u);
  EXPECT_EQ(m.model, papertrack_msg_MODEL_ISOMETRIC);
  EXPECT_TRUE(m.initialised);
  EXPECT_EQ(m.grid_cols, 3);
  EXPECT_EQ(m.grid_rows, 2);
  ASSERT_EQ(m.nodes_m._length, 18u);
  for (std::uint32_t k = 0; k < 18; ++k)
    EXPECT_FLOAT_EQ(m.nodes_m._buffer[k], 0.001f * static_cast<float>(k));
  ASSERT_EQ(m.frames._length, 1u);
  EXPECT_EQ(dds::text(m.frames._buffer[0].camera_id), "cam7");
  EXPECT_EQ(m.frames._buffer[0].frame_number, 42u);
  EXPECT_DOUBLE_EQ(m.residual_rms_m, 0.00125);
  EXPECT_DOUBLE_EQ(m.update_duration_s, 0.0);
  // A member the old type lacks comes as zero: "not sent".
  EXPECT_EQ(m.incarnation.random_id, 0u);
  EXPECT_EQ(dds::text(m.incarnation.host), "");
  EXPECT_EQ(m.node_support._length, 0u);  // issue 14's per-node confidence: not said
  EXPECT_TRUE(dds::node_confidence_of(m).empty());
  // ... and so does the next one: not a single lucky sample.
  const auto next = reader.take_one(5000ms);
  ASSERT_TRUE(next);
  EXPECT_GT(next->sample->update_number, m.update_number);
  peer.stop(2000ms);
}

void old_reader_reads_a_new_writer() {
  const fs::path dir = testing::scratch_dir("old_reader");
  auto participant = dds::Participant::create(dds::DomainConfig::loopback(kDomain), "new writer");
  dds::Topic<dds::Paper3DMsg> topic(participant);
  dds::Writer<dds::Paper3DMsg> writer(participant, topic);
  auto peer = start_peer("read", kDomain, dir, {"--count", "3", "--duration", "20"});

  // A 3 x 2 grid, as the library writes it (with every member of today's type filled in: the
  // incarnation and the node confidence the old type lacks included).
  models::PaperState state;
  state.kind = models::ModelKind::kPhysics;
  state.initialised = true;
  state.stale = false;
  state.surface = models::make_paper_grid(markers::SheetSpec{}, 3, 2);
  for (int k = 0; k < 6; ++k)
    state.surface.nodes_m[k] = Eigen::Vector3d(0.01 * k, 0.02 * k, 0.003 * k);
  state.residual_rms_m = 0.0005;
  const std::vector<dds::FrameRef> frames{{"cam3", 9, 123}};
  const std::vector<models::NodeConfidence> confidence(6, {models::NodeSupport::kData, 1.5, 0.0});
  const auto end = Clock::now() + 20s;
  std::uint64_t n = 0;
  while (peer.running() && Clock::now() < end) {
    state.updates = ++n;
    writer.write(*dds::to_paper3d(state, frames, confidence));
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_EQ(peer.wait_for(2000ms), 0)
      << "the old reader got nothing: " << read_text(dir / "peer.err");
  const std::string out = read_text(dir / "peer.log");
  EXPECT_NE(out.find("model=1 initialised=1 grid=3x2 nodes=18 node5=0.0030 frames=1 camera=cam3 "
                     "residual_rms_m=0.00050"),
            std::string::npos)
      << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 3) << out;
}

TEST(TypeEvolution, OldAndNewPaper3DReadEachOther) {
  {
    SCOPED_TRACE("old writer, new reader");
    new_reader_reads_an_old_writer();
  }
  {
    SCOPED_TRACE("new writer, old reader");
    old_reader_reads_a_new_writer();
  }
}

}  // namespace
}  // namespace papertrack
