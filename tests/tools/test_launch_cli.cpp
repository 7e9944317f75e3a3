// papertrack launch as an operator runs it: services of the plan's host started, stopped after
// --duration or on SIGTERM (children included), failures reported in the exit code.
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <sstream>
#include <thread>

#include "papertrack/process/child_process.hpp"
#include "papertrack/process/launch_plan.hpp"
#include "support/run_program.hpp"

namespace papertrack {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

const std::string kPapertrack =
    std::string(PAPERTRACK_BINARY_DIR) + "/services/papertrack/papertrack";

fs::path write_plan(const fs::path& dir, const std::string& services) {
  const fs::path plan = dir / "plan.json";
  std::ofstream(plan) << R"({"name": "test", "env": {"PT_DIR": "${plan_dir}"}, "services": [)"
                      << services << "]}";
  return plan;
}

std::string sh(const std::string& name, const std::string& script, const std::string& extra = "") {
  return R"({"name": ")" + name + R"(", "program": "/bin/sh", "args": ["-c", ")" + script +
         R"("])" + extra + "}";
}

pid_t read_pid(const fs::path& file) {
  pid_t pid = -1;
  for (int i = 0; i < 300 && pid < 0; ++i) {
    std::ifstream in(file);
    if (!(in >> pid)) pid = -1;
    if (pid < 0) std::this_thread::sleep_for(10ms);
  }
  return pid;
}

TEST(LaunchCli, RunsTheHostsServicesForTheDuration) {
  const fs::path dir = testing::scratch_dir("run");
  const auto plan = write_plan(
      dir, sh("a", "echo $PT_DIR > $PT_DIR/a.txt; exec sleep 60") + "," + sh("b", "exec sleep 60") +
               "," + sh("elsewhere", "touch $PT_DIR/elsewhere.txt", R"(, "host": "other")"));
  const auto start = std::chrono::steady_clock::now();
  const auto r =
      testing::run_program(kPapertrack, {"launch", plan.string(), "--duration", "1"}, dir);
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("started a"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stopped b"), std::string::npos) << r.out;
  EXPECT_GE(took, 900ms);
  EXPECT_LT(took, 8s);
  std::ifstream a(dir / "a.txt");
  std::string env_dir;
  a >> env_dir;
  EXPECT_EQ(fs::path(env_dir), fs::absolute(dir));  // env with ${plan_dir} reached the service
  EXPECT_FALSE(fs::exists(dir / "elsewhere.txt"));  // another host's service did not run
}

TEST(LaunchCli, SigtermStopsEveryServiceAndItsChildren) {
  const fs::path dir = testing::scratch_dir("sigterm");
  const auto plan = write_plan(dir, sh("forks", "sleep 60 & echo $! > $PT_DIR/grandchild; wait"));
  process::SpawnOptions options;
  options.argv = {kPapertrack, "launch", plan.string()};
  options.stdout_path = dir / "out.txt";
  auto launcher = process::ChildProcess::spawn(options);
  const pid_t grandchild = read_pid(dir / "grandchild");
  ASSERT_GT(grandchild, 0);
  EXPECT_EQ(::kill(grandchild, 0), 0);
  ::kill(launcher.pid(), SIGTERM);  // the launcher only, as systemd or a shell would
  EXPECT_EQ(launcher.wait_for(8s), 0);
  for (int i = 0; i < 300 && ::kill(grandchild, 0) == 0; ++i)
    std::this_thread::sleep_for(10ms);
  EXPECT_NE(::kill(grandchild, 0), 0) << "a service's child outlived the launcher";
}

TEST(LaunchCli, AServiceThatKeepsFailingFailsTheLaunch) {
  const fs::path dir = testing::scratch_dir("fails");
  const auto plan = write_plan(dir, sh("broken", "exit 4", R"(, "restart": "never")"));
  const auto r = testing::run_program(kPapertrack, {"launch", plan.string()}, dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("broken exited with 4"), std::string::npos) << r.out;
}

TEST(LaunchCli, BadPlansAndCommandLines) {
  const fs::path dir = testing::scratch_dir("bad");
  auto r = testing::run_program(kPapertrack, {"launch"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("launch needs one plan file"), std::string::npos) << r.err;
  r = testing::run_program(kPapertrack, {"launch", (dir / "none.json").string()}, dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("none.json: cannot read"), std::string::npos) << r.err;
  const auto plan = write_plan(dir, R"({"name": "x", "program": "papertrack-nothing-such"})");
  r = testing::run_program(kPapertrack, {"launch", plan.string()}, dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("program 'papertrack-nothing-such' not found"), std::string::npos) << r.err;
  r = testing::run_program(kPapertrack, {"launch", plan.string(), "--host", "nowhere"}, dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no services for host 'nowhere'"), std::string::npos) << r.err;
  std::ofstream(dir / "broken.json") << "{\"services\": 3}";
  r = testing::run_program(kPapertrack, {"launch", (dir / "broken.json").string()}, dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("\"services\" must be a non-empty array"), std::string::npos) << r.err;
}

TEST(LaunchPlans, TheDeployedPlansParseAndNameBuiltPrograms) {
  int plans = 0;
  for (const auto& entry :
       fs::directory_iterator(fs::path(PAPERTRACK_SOURCE_DIR) / "deploy/launch")) {
    if (entry.path().extension() != ".json") continue;
    ++plans;
    const auto plan = process::read_launch_plan(entry.path());
    EXPECT_FALSE(plan.services.empty()) << entry.path();
    for (const auto& service : plan.services) {
      const std::string folder = service.program.substr(std::string("papertrack-").size());
      EXPECT_TRUE(
          fs::exists(fs::path(PAPERTRACK_BINARY_DIR) / "services" / folder / service.program))
          << entry.path() << ": " << service.name << " runs " << service.program
          << ", which the build does not make";
      for (const auto& arg : service.args) {
        if (arg.find("deploy/") != std::string::npos || arg.find("/../") != std::string::npos) {
          EXPECT_TRUE(fs::exists(arg)) << entry.path() << ": " << service.name << ": " << arg;
        }
      }
    }
  }
  EXPECT_GE(plans, 2);
}

TEST(LaunchPlans, TheDemoPlanRunsOnLoopback) {
  const fs::path dir = testing::scratch_dir("demo_plan");
  const auto r = testing::run_program(
      kPapertrack,
      {"launch", std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/launch/demo.json", "--duration", "4",
       "--log-dir", dir.string()},
      dir);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("started modeller"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("exited"), std::string::npos) << "a service died:\n" << r.out;
}

}  // namespace
}  // namespace papertrack
