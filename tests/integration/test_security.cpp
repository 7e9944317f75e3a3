// DDS Security with real processes over loopback DDS (docs/security.md): the identities made by
// deploy/security/make_identities.sh --test-identities (the fixture test security_identities,
// in SECURITY_DIR), Cyclone's own plugins. Every process a test starts is owned by a
// ChildProcess (stopped by its destructor, also when an assertion fails); every monitor run is
// bounded by --duration and timeout(1). Domain ids 141-147, one per test (146 and 147: the
// revoked certificates; 148 is kept for them and unused).

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "papertrack/process/child_process.hpp"
#include "support/run_program.hpp"
#include "support/scratch.hpp"

namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using papertrack::process::ChildProcess;
using papertrack::testing::ProgramResult;
using papertrack::testing::run_program;
using papertrack::testing::scratch_dir;
namespace fs = std::filesystem;

/// A role's secured configuration, or "insecure": the plain loopback configuration.
std::string config_of(const std::string& role) {
  if (role == "insecure") return std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/dds/loopback.xml";
  return std::string(SECURITY_DIR) + "/" + role + ".xml";
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// dds_test_writer with the configuration `config`, writing `topic` (Paper2D: camera `id`;
/// RobotCommand: robot `id`); its output in dir/writer-LABEL-TOPIC-ID.{out,err}.
ChildProcess writer_with(int domain, const std::string& label, const std::string& config,
                         const std::string& topic, const std::string& id, const fs::path& dir) {
  const std::string name = "writer-" + label + "-" + topic + "-" + id;
  return ChildProcess::spawn(
      {{WRITER_PROGRAM, "--domain", std::to_string(domain), "--topic", topic, "--rate", "20",
        "--camera", id, "--duration", "60", "--config", config},
       {{"CYCLONEDDS_URI", ""}},
       dir / (name + ".out"),
       dir / (name + ".err")});
}

/// dds_test_writer as `role`.
ChildProcess writer(int domain, const std::string& role, const std::string& topic,
                    const std::string& id, const fs::path& dir) {
  return writer_with(domain, role, config_of(role), topic, id, dir);
}

/// A writer that DDS Security refuses exits at once: its status and stderr.
std::pair<std::optional<int>, std::string> refused_writer(int domain, const std::string& role,
                                                          const std::string& topic,
                                                          const fs::path& dir) {
  ChildProcess w = writer(domain, role, topic, "sim", dir);
  const auto status = w.wait_for(10s);
  return {status, read_file(dir / ("writer-" + role + "-" + topic + "-sim.err"))};
}

/// The secured domain's world: papertrack-sim run as the robot role, writing WorldState at 30 Hz.
ChildProcess secured_sim(int domain, const fs::path& dir) {
  return ChildProcess::spawn({{SIM_PROGRAM, "run", "--scenario", "flat", "--loop", "--domain",
                               std::to_string(domain), "--config", config_of("robot")},
                              {{"CYCLONEDDS_URI", ""}},
                              dir / "sim.out",
                              dir / "sim.err"});
}

/// `papertrack-monitor hz TOPIC --json` as `role` for `duration_s`, started now (runs beside the
/// caller); finish() waits for it and parses its summary.
struct MonitorRun {
  MonitorRun(int domain, const std::string& role, const std::string& topic, double duration_s,
             const fs::path& dir)
      : MonitorRun(domain, role, config_of(role), topic, duration_s, dir) {}
  /// With the configuration `config`; output in dir/monitor-LABEL-TOPIC.{out,err}.
  MonitorRun(int domain, const std::string& label, const std::string& config,
             const std::string& topic, double duration_s, const fs::path& dir)
      : out(dir / ("monitor-" + label + "-" + topic + ".out")),
        err(dir / ("monitor-" + label + "-" + topic + ".err")),
        child(ChildProcess::spawn(
            {{"timeout", "60", MONITOR_PROGRAM, "hz", topic, "--json", "--duration",
              std::to_string(duration_s), "--domain", std::to_string(domain), "--config", config},
             {{"CYCLONEDDS_URI", ""}},
             out,
             err})) {}
  json finish() {
    const auto status = child.wait_for(70s);
    EXPECT_EQ(status, 0) << read_file(err);
    const std::string text = read_file(out);
    return text.empty() ? json::object() : json::parse(text);
  }
  fs::path out, err;
  ChildProcess child;
};

/// How long a monitor watches: a secured participant's handshakes took up to 6.4 s at load 18
/// (docs/benchmarks.md, "DDS Security"), and a check for nothing is worth only as much as the
/// control beside it that received something in the same window.
constexpr double kWindow_s = 8.0;

std::int64_t samples(const json& summary) {
  return summary.value("samples", std::int64_t{-1});
}

/// The last "N commands" of papertrack-sim run --robot's status lines so far (-1: none yet).
long commands_acted_on(const fs::path& sim_out) {
  const std::string text = read_file(sim_out);
  static const std::regex kCommands(R"(([0-9]+) commands)");
  long last = -1;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kCommands);
       it != std::sregex_iterator(); ++it)
    last = std::stol((*it)[1]);
  return last;
}

TEST(Security, UnauthenticatedParticipantSeesNothingAndCannotWrite) {
  constexpr int kDomain = 141;
  const auto dir = scratch_dir("unauthenticated");
  auto sim = secured_sim(kDomain, dir);
  // A plain participant writes Paper3D into it.
  auto intruder = writer(kDomain, "insecure", "Paper3D", "x", dir);
  MonitorRun secured_world(kDomain, "monitor", "WorldState", kWindow_s, dir);
  MonitorRun secured_paper3d(kDomain, "monitor", "Paper3D", kWindow_s, dir);
  MonitorRun plain_world(kDomain, "insecure", "WorldState", kWindow_s, dir);
  const auto list =
      run_program("timeout",
                  {"60", MONITOR_PROGRAM, "list", "--json", "--duration", "4", "--domain",
                   std::to_string(kDomain), "--config", config_of("insecure")},
                  dir);
  const json world = secured_world.finish();
  EXPECT_GT(samples(world), 10) << "the secured monitor must read the secured world: " << world;
  EXPECT_EQ(samples(secured_paper3d.finish()), 0) << "the plain writer's Paper3D got in";
  const json plain = plain_world.finish();
  EXPECT_EQ(samples(plain), 0) << plain;
  EXPECT_EQ(plain.value("writers", -1), 0) << plain;
  // Participant announcements are plain in DDS Security (docs/security.md); the secured
  // endpoints are not: the plain monitor lists only the plain processes' (the intruder's writer,
  // its own WorldState reader).
  ASSERT_EQ(list.exit_code, 0) << list.err;
  const json l = json::parse(list.out);
  for (const auto& e : l["endpoints"]) {
    EXPECT_NE(e["pid"], sim.pid()) << e;
    EXPECT_FALSE(e["kind"] == "writer" && e["topic"] == "WorldState") << e;
    EXPECT_FALSE(e["kind"] == "reader" && e["topic"] == "Paper3D") << e;
  }
}

TEST(Security, CaptureIdentityCannotPublishRobotCommandOrPaper3D) {
  constexpr int kDomain = 142;
  const auto dir = scratch_dir("capture");
  // With its own permissions, the capture cannot even create the writers.
  for (const std::string topic : {"RobotCommand", "Paper3D"}) {
    const auto [status, err] = refused_writer(kDomain, "capture", topic, dir);
    EXPECT_EQ(status, 1) << topic;
    EXPECT_NE(err.find("Not Allowed By Security"), std::string::npos) << topic << ": " << err;
  }
  // With permissions it signed itself (its key stolen), it can: the robot driver and every
  // reader check them against the permissions CA and never take a sample.
  auto sim = ChildProcess::spawn(
      {{SIM_PROGRAM, "run", "--robot", "--robot-id", "sim", "--status-period", "1", "--domain",
        std::to_string(kDomain), "--config", config_of("robot")},
       {{"CYCLONEDDS_URI", ""}},
       dir / "sim.out",
       dir / "sim.err"});
  auto forged_command = writer(kDomain, "forged", "RobotCommand", "sim", dir);
  auto forged_paper3d = writer(kDomain, "forged", "Paper3D", "x", dir);
  MonitorRun commands(kDomain, "monitor", "RobotCommand", kWindow_s, dir);
  MonitorRun paper3d(kDomain, "monitor", "Paper3D", kWindow_s, dir);
  // The control: the same kind of monitor, at the same time, reads the driver's RobotState.
  MonitorRun states(kDomain, "monitor", "RobotState", kWindow_s, dir);
  EXPECT_EQ(samples(commands.finish()), 0);
  EXPECT_EQ(samples(paper3d.finish()), 0);
  EXPECT_GT(samples(states.finish()), 0);
  EXPECT_TRUE(forged_command.running()) << "the forged writer must have been running";
  EXPECT_EQ(commands_acted_on(dir / "sim.out"), 0) << read_file(dir / "sim.out");
  // The control: the task controller's identity reaches the same driver.
  auto task = writer(kDomain, "task", "RobotCommand", "sim", dir);
  const auto until = std::chrono::steady_clock::now() + 15s;
  while (commands_acted_on(dir / "sim.out") <= 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(200ms);
  EXPECT_GT(commands_acted_on(dir / "sim.out"), 0) << read_file(dir / "sim.out");
}

TEST(Security, MonitorReadsButItsWritesAreRefused) {
  constexpr int kDomain = 143;
  const auto dir = scratch_dir("monitor");
  auto modeller = writer(kDomain, "modeller", "Paper3D", "x", dir);
  MonitorRun paper3d(kDomain, "monitor", "Paper3D", kWindow_s, dir);
  for (const std::string topic : {"Paper3D", "RobotCommand"}) {
    const auto [status, err] = refused_writer(kDomain, "monitor", topic, dir);
    EXPECT_EQ(status, 1) << topic;
    EXPECT_NE(err.find("Not Allowed By Security"), std::string::npos) << topic << ": " << err;
  }
  EXPECT_GT(samples(paper3d.finish()), 5);
}

TEST(Security, ExpiredOrUntrustedCertificateIsRefused) {
  constexpr int kDomain = 144;
  const auto dir = scratch_dir("certificates");
  // An expired certificate: Cyclone refuses to create the participant.
  auto expired = writer(kDomain, "expired", "Paper2D", "expired", dir);
  EXPECT_EQ(expired.wait_for(10s), 1);
  EXPECT_NE(read_file(dir / "writer-expired-Paper2D-expired.err").find("certificate has expired"),
            std::string::npos)
      << read_file(dir / "writer-expired-Paper2D-expired.err");
  // A certificate of a CA the deployment does not trust: it runs, nobody authenticates it.
  auto untrusted = writer(kDomain, "untrusted", "Paper2D", "untrusted", dir);
  auto capture = writer(kDomain, "capture", "Paper2D", "cam0", dir);
  MonitorRun paper2d(kDomain, "monitor", "Paper2D", kWindow_s, dir);
  const json summary = paper2d.finish();
  EXPECT_TRUE(untrusted.running());
  ASSERT_TRUE(summary.contains("per_instance")) << summary;
  EXPECT_TRUE(summary["per_instance"].contains("cam0")) << summary;
  EXPECT_FALSE(summary["per_instance"].contains("untrusted")) << summary;
}

TEST(Security, RevokedCertificateIsRefused) {
  constexpr int kDomain = 146;
  const auto dir = scratch_dir("revoked");
  // Its own configuration names the revocation list: the participant is not even created.
  const auto [status, err] = refused_writer(kDomain, "revoked", "Paper2D", dir);
  EXPECT_EQ(status, 1);
  EXPECT_NE(err.find("certificate revoked"), std::string::npos) << err;
  // Its holder leaves the list out (revoked-nocrl.xml): it runs, and every participant that
  // reads the list refuses it. The secured domain: the simulator's WorldState and a capture's
  // Paper2D.
  auto sim = secured_sim(kDomain, dir);
  auto revoked = writer(kDomain, "revoked-nocrl", "Paper2D", "revoked", dir);
  auto capture = writer(kDomain, "capture", "Paper2D", "cam0", dir);
  MonitorRun paper2d(kDomain, "monitor", "Paper2D", kWindow_s, dir);
  MonitorRun revoked_world(kDomain, "revoked-nocrl", "WorldState", kWindow_s, dir);
  // The control: the same reader with a certificate that is not revoked (the capture's; the
  // revoked one has the capture's permissions).
  MonitorRun capture_world(kDomain, "capture", "WorldState", kWindow_s, dir);
  const json summary = paper2d.finish();
  EXPECT_TRUE(revoked.running()) << "the revoked writer must have been running";
  ASSERT_TRUE(summary.contains("per_instance")) << summary;
  EXPECT_TRUE(summary["per_instance"].contains("cam0")) << summary;
  EXPECT_FALSE(summary["per_instance"].contains("revoked")) << summary;
  const json seen = revoked_world.finish();
  EXPECT_EQ(samples(seen), 0) << seen;
  EXPECT_EQ(seen.value("writers", -1), 0) << seen;
  const json control = capture_world.finish();
  EXPECT_GT(samples(control), 10) << control;
}

TEST(Security, RevocationReachesOnlyParticipantsCreatedAfterIt) {
  constexpr int kDomain = 147;
  const auto dir = scratch_dir("revoked-while-running");
  // Identities of its own: revoking one must not change the other tests' revocation list.
  const fs::path ids = dir / "identities";
  const std::string script =
      std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/security/make_identities.sh";
  const ProgramResult made = run_program("bash", {script, ids.string()}, dir);
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const auto config = [&](const std::string& role) { return (ids / (role + ".xml")).string(); };
  auto capture = writer_with(kDomain, "capture", config("capture"), "Paper2D", "cam0", dir);
  auto modeller = writer_with(kDomain, "modeller", config("modeller"), "Paper3D", "x", dir);
  // Runs across the revocation: 20 s, the revocation 8 s in.
  constexpr double kAcross_s = 20.0;
  MonitorRun running(kDomain, "running", config("monitor"), "Paper2D", kAcross_s, dir);
  std::this_thread::sleep_for(std::chrono::duration<double>(kWindow_s));
  const ProgramResult revoked =
      run_program("bash", {script, "--revoke", "capture", ids.string()}, dir);
  ASSERT_EQ(revoked.exit_code, 0) << revoked.err;
  // Created after the revocation: they read the new list.
  MonitorRun later(kDomain, "later", config("monitor"), "Paper2D", kWindow_s, dir);
  MonitorRun later_control(kDomain, "later", config("monitor"), "Paper3D", kWindow_s, dir);
  // The capture restarted (its configuration names the list): refused at creation.
  auto restarted = writer_with(kDomain, "restarted", config("capture"), "Paper2D", "cam1", dir);
  EXPECT_EQ(restarted.wait_for(10s), 1);
  const std::string restarted_err = read_file(dir / "writer-restarted-Paper2D-cam1.err");
  EXPECT_NE(restarted_err.find("certificate revoked"), std::string::npos) << restarted_err;
  const json after = later.finish();
  EXPECT_EQ(samples(after), 0) << after;
  EXPECT_GT(samples(later_control.finish()), 5);
  // The monitor that was running keeps the list it read at its start, and with it the
  // authenticated capture: its samples went on arriving after the revocation (at 20 Hz, at most
  // 160 in the 8 s before it; 20 Hz for most of 20 s after a handshake of up to 6.4 s).
  const json across = running.finish();
  EXPECT_TRUE(capture.running());
  EXPECT_GT(samples(across), 200) << across;
}

TEST(Security, SecuredDemoTracks) {
  constexpr int kDomain = 145;
  const auto dir = scratch_dir("demo");
  const ProgramResult r =
      run_program("timeout",
                  {"120", PAPERTRACK_PROGRAM, "demo", "--secure", "--duration", "12", "--domain",
                   std::to_string(kDomain), "--out", dir.string(), "--quiet"},
                  dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("security/demo.xml"), std::string::npos) << r.out;
  // The same judgement as the plain demo's: the surface against the world's truth.
  static const std::regex kSurface(R"(last update\): surface ([0-9.]+) mm RMS)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, kSurface)) << r.out;
  EXPECT_LT(std::stod(m[1]), 3.0) << r.out;
}

}  // namespace

TEST(Security, DemoSecureFlagsAreChecked) {
  // No DDS traffic: each is refused before a participant exists.
  const auto dir = scratch_dir("flags");
  auto demo = [&](std::vector<std::string> args) {
    args.insert(args.begin(), "demo");
    args.insert(args.end(), {"--out", dir.string(), "--duration", "1"});
    return run_program(PAPERTRACK_PROGRAM, args, dir);
  };
  auto r = demo({"--secure", "--config", config_of("insecure")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--secure gives every process its role's configuration"), std::string::npos)
      << r.err;
  r = demo({"--secure-dir", SECURITY_DIR});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--secure-dir needs --secure"), std::string::npos) << r.err;
  r = demo({"--secure", "--domain", "231"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("up to 230"), std::string::npos) << r.err;
  r = demo({"--secure", "--secure-dir", (dir / "missing").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("has no capture.xml"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}
