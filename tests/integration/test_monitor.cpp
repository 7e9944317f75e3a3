// papertrack-monitor against real processes over loopback DDS. Every process a test starts is
// owned by a ChildProcess (stopped by its destructor, also when an assertion fails) and every
// monitor run is bounded by --duration and timeout(1). Domain ids 150-169, one per test.

#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "papertrack/process/child_process.hpp"
#include "support/run_program.hpp"
#include "support/scratch.hpp"

namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using papertrack::process::ChildProcess;
using papertrack::testing::run_program;
using papertrack::testing::scratch_dir;

ChildProcess writer(int domain, const std::string& topic, double rate, const std::string& camera,
                    const std::filesystem::path& dir) {
  return ChildProcess::spawn(
      {{WRITER_PROGRAM, "--domain", std::to_string(domain), "--topic", topic, "--rate",
        std::to_string(rate), "--camera", camera, "--duration", "60"},
       {{"CYCLONEDDS_URI", ""}},
       dir / ("writer-" + camera + ".out"),
       dir / ("writer-" + camera + ".err")});
}

papertrack::testing::ProgramResult monitor(std::vector<std::string> args,
                                           const std::filesystem::path& dir) {
  // Explicitly loopback whatever the environment says (a later --config wins).
  const std::string loopback = std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/dds/loopback.xml";
  args.insert(args.begin(), {"60", MONITOR_PROGRAM, "--config", loopback});
  return run_program("timeout", args, dir);
}

std::vector<json> json_lines(const std::string& out) {
  std::vector<json> lines;
  std::stringstream ss(out);
  std::string line;
  while (std::getline(ss, line))
    if (!line.empty()) lines.push_back(json::parse(line));
  return lines;
}

TEST(Monitor, ListsAWriterProcess) {
  const auto dir = scratch_dir("list");
  auto w = writer(150, "Paper2D", 20, "cam7", dir);
  const auto r = monitor({"list", "--json", "--domain", "150", "--duration", "2"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  EXPECT_EQ(j["domain"], 150);
  bool found_participant = false;
  for (const auto& p : j["participants"])
    if (p["pid"] == w.pid()) {
      found_participant = true;
      EXPECT_EQ(p["service"], "dds-test-writer");
      EXPECT_FALSE(p["hostname"].get<std::string>().empty());
      EXPECT_EQ(p["process"], "dds_test_writer");
    }
  EXPECT_TRUE(found_participant) << r.out;
  bool found_writer = false;
  for (const auto& e : j["endpoints"])
    if (e["kind"] == "writer" && e["topic"] == "Paper2D" && e["pid"] == w.pid()) {
      found_writer = true;
      EXPECT_EQ(e["type"], "papertrack::msg::Paper2D");
      EXPECT_TRUE(e["reliable"].get<bool>());
    }
  EXPECT_TRUE(found_writer) << r.out;
  // The text form names the process too.
  const auto t = monitor({"list", "--domain", "150", "--duration", "1.5"}, dir);
  EXPECT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("dds_test_writer"), std::string::npos) << t.out;
}

TEST(Monitor, EchoesASample) {
  const auto dir = scratch_dir("echo");
  auto w = writer(151, "Paper2D", 20, "cam3", dir);
  const auto r = monitor(
      {"echo", "Paper2D", "--json", "--domain", "151", "--count", "2", "--duration", "20"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 2u) << r.out;
  EXPECT_EQ(lines[0]["topic"], "Paper2D");
  EXPECT_EQ(lines[0]["data"]["camera_id"], "cam3");
  EXPECT_EQ(lines[0]["data"]["markers"].size(), 1u);
  EXPECT_LT(lines[0]["data"]["frame_number"].get<int>(),
            lines[1]["data"]["frame_number"].get<int>());
  EXPECT_GE(lines[0]["arrival_ns"].get<std::int64_t>(),
            lines[0]["source_time_ns"].get<std::int64_t>());
}

TEST(Monitor, HzReportsTheRatePerCamera) {
  const auto dir = scratch_dir("hz");
  auto a = writer(152, "Paper2D", 50, "cam0", dir);
  auto b = writer(152, "Paper2D", 10, "cam1", dir);
  std::this_thread::sleep_for(500ms);
  const auto r = monitor({"hz", "Paper2D", "--json", "--domain", "152", "--duration", "3"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  EXPECT_NEAR(j["rate_hz"].get<double>(), 60.0, 12.0) << r.out;
  EXPECT_NEAR(j["per_instance"]["cam0"]["rate_hz"].get<double>(), 50.0, 10.0) << r.out;
  EXPECT_NEAR(j["per_instance"]["cam1"]["rate_hz"].get<double>(), 10.0, 3.0) << r.out;
  EXPECT_EQ(j["writers"], 2);
  EXPECT_TRUE(j["invalid"].empty()) << r.out;  // the writers' samples are sound
}

TEST(Monitor, LateMonitorGetsTheLatestPaper3DAtOnce) {
  const auto dir = scratch_dir("late");
  auto w = writer(153, "Paper3D", 2, "model", dir);
  std::this_thread::sleep_for(2s);  // several updates before the monitor starts
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = monitor(
      {"echo", "Paper3D", "--json", "--domain", "153", "--count", "1", "--duration", "20"}, dir);
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_GE(lines[0]["data"]["update_number"].get<int>(), 3);
  EXPECT_EQ(lines[0]["data"]["nodes_m"].size(), 525u);
  // Updates come every 500 ms: getting one within ~half that means it was the stored one (the
  // program's own start-up, ~0.1 s, included).
  EXPECT_LT(elapsed, 450ms);
}

TEST(Monitor, DelayAndBandwidth) {
  const auto dir = scratch_dir("delay");
  auto w = writer(154, "Paper3D", 50, "model", dir);
  const auto d = monitor({"delay", "Paper3D", "--json", "--domain", "154", "--duration", "2"}, dir);
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const auto dj = json::parse(d.out);
  EXPECT_EQ(dj["reference"], "data_time_ns");
  EXPECT_GT(dj["samples"].get<int>(), 10);  // ~100 on a quiet machine
  // The writer stamps data 1 ms before it publishes.
  EXPECT_GE(dj["delay_ms"]["median"].get<double>(), 1.0);
  EXPECT_LT(dj["delay_ms"]["median"].get<double>(), 20.0);
  const auto b = monitor({"bw", "Paper3D", "--json", "--domain", "154", "--duration", "2"}, dir);
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto bj = json::parse(b.out);
  // 525 nodes and normals of 3 floats: > 12.6 kB per sample, at ~50 Hz.
  EXPECT_GT(bj["mean_sample_bytes"].get<double>(), 12600.0);
  EXPECT_LT(bj["mean_sample_bytes"].get<double>(), 14000.0);
  EXPECT_NEAR(bj["bytes_per_s"].get<double>() / bj["mean_sample_bytes"].get<double>(), 50.0, 12.0);
}

TEST(Monitor, BadCommandLinesAreOneLineErrors) {
  const auto dir = scratch_dir("bad");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"echo", "NoSuchTopic", "--duration", "1", "--domain", "155"},
        {"frobnicate"},
        {"hz"},
        {"list", "--bogus"},
        {"hz", "Paper2D", "--domain", "999"},
        {"list", "--duration", "abc"}}) {
    const auto r = monitor(args, dir);
    EXPECT_EQ(r.exit_code, 2) << args[0] << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("papertrack-monitor: ", 0), 0u) << r.err;
  }
  const auto r = monitor({"echo", "NoSuchTopic", "--domain", "155"}, dir);
  EXPECT_NE(r.err.find("Paper2D"), std::string::npos);  // the known topics are listed
  // A configuration file that does not exist.
  const auto c = monitor({"list", "--domain", "155", "--config", "/nonexistent.xml"}, dir);
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.err.find("/nonexistent.xml"), std::string::npos) << c.err;
}

TEST(Monitor, ExitsCleanlyOnSigterm) {
  const auto dir = scratch_dir("sigterm");
  auto w = writer(156, "Paper2D", 20, "cam0", dir);
  auto m = ChildProcess::spawn({{MONITOR_PROGRAM, "hz", "Paper2D", "--json", "--domain", "156"},
                                {{"CYCLONEDDS_URI", ""}},
                                dir / "monitor.out",
                                dir / "monitor.err"});
  std::this_thread::sleep_for(1500ms);
  m.signal(SIGTERM);
  const auto status = m.wait_for(5s);
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 0);
  std::ifstream out(dir / "monitor.out");
  json j;
  out >> j;  // the summary was printed before exiting
  EXPECT_GT(j["samples"].get<int>(), 5);
}

TEST(Monitor, TwelveProcessesOnLoopbackFindEachOther) {
  // Beyond Cyclone's default of 10 participants per host with ParticipantIndex auto.
  const auto dir = scratch_dir("many");
  std::vector<ChildProcess> writers;
  for (int i = 0; i < 12; ++i)
    writers.push_back(writer(157, "Paper2D", 5, "cam" + std::to_string(i), dir));
  std::this_thread::sleep_for(1s);
  const auto r = monitor({"hz", "Paper2D", "--json", "--domain", "157", "--duration", "3"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json::parse(r.out);
  EXPECT_EQ(j["writers"], 12) << r.out;
  EXPECT_EQ(j["per_instance"].size(), 12u) << r.out;
  for (auto& w : writers)
    EXPECT_TRUE(w.running());
}

}  // namespace
