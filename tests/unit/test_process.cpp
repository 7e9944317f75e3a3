// Child processes, launch plans and the supervisor: exit codes, whole process groups stopped,
// clear errors for programs that cannot run and plans that cannot be read, restarts by policy.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "papertrack/process/child_process.hpp"
#include "papertrack/process/launch_plan.hpp"
#include "papertrack/process/stop_signal.hpp"
#include "papertrack/process/supervisor.hpp"
#include "support/scratch.hpp"

namespace papertrack::process {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

ChildProcess shell(const std::string& script, const SpawnOptions& base = {}) {
  SpawnOptions options = base;
  options.argv = {"/bin/sh", "-c", script};
  return ChildProcess::spawn(options);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool pid_alive(pid_t pid) {
  return ::kill(pid, 0) == 0;
}

TEST(ChildProcess, ReportsTheExitCode) {
  auto child = shell("exit 3");
  EXPECT_EQ(child.wait_for(5s), 3);
  EXPECT_FALSE(child.running());
}

TEST(ChildProcess, StopEndsTheWholeProcessGroup) {
  const fs::path dir = testing::scratch_dir("group");
  // The shell starts a grandchild and reports its pid; stopping the child must end it too.
  auto child = shell("sleep 60 & echo $! > " + (dir / "grandchild").string() + "; wait");
  pid_t grandchild = -1;
  for (int i = 0; i < 200 && grandchild < 0; ++i) {
    std::this_thread::sleep_for(10ms);
    std::istringstream(read_text(dir / "grandchild")) >> grandchild;
  }
  ASSERT_GT(grandchild, 0);
  ASSERT_TRUE(pid_alive(grandchild));
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(child.stop(2s), 128 + SIGTERM);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 2s);
  for (int i = 0; i < 200 && pid_alive(grandchild); ++i)
    std::this_thread::sleep_for(10ms);
  EXPECT_FALSE(pid_alive(grandchild));
}

TEST(ChildProcess, KillsAChildThatIgnoresSigterm) {
  auto child = shell("trap '' TERM; while :; do sleep 0.05; done");
  std::this_thread::sleep_for(100ms);  // let the trap be set
  EXPECT_EQ(child.stop(300ms), 128 + SIGKILL);
}

TEST(ChildProcess, TheDestructorStopsTheChild) {
  pid_t pid = -1;
  {
    auto child = shell("sleep 60");
    pid = child.pid();
    ASSERT_TRUE(pid_alive(pid));
  }
  EXPECT_FALSE(pid_alive(pid));  // reaped: not even a zombie
}

TEST(ChildProcess, EnvironmentAndOutputFiles) {
  const fs::path dir = testing::scratch_dir("env");
  SpawnOptions options;
  options.env = {{"PAPERTRACK_TEST_VALUE", "forty-two"}};
  options.stdout_path = dir / "out.txt";
  options.stderr_path = dir / "err.txt";
  auto child = shell("echo $PAPERTRACK_TEST_VALUE; echo oops >&2", options);
  ASSERT_EQ(child.wait_for(5s), 0);
  EXPECT_EQ(read_text(dir / "out.txt"), "forty-two\n");
  EXPECT_EQ(read_text(dir / "err.txt"), "oops\n");
}

TEST(ChildProcess, AProgramThatCannotRunIsAClearError) {
  SpawnOptions options;
  options.argv = {"/nonexistent/papertrack-nothing"};
  try {
    ChildProcess::spawn(options);
    FAIL() << "no error";
  } catch (const SpawnError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot run /nonexistent/papertrack-nothing"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ChildProcess::spawn(SpawnOptions{}), SpawnError);
  options.argv = {"/bin/true"};
  options.stdout_path = "/proc/papertrack/cannot/exist";
  EXPECT_THROW(ChildProcess::spawn(options), SpawnError);
}

TEST(CpuTime, GrowsWithWorkAndIsNothingForNoProcess) {
  auto busy = shell("i=0; while [ $i -lt 200000 ]; do i=$((i+1)); done; sleep 60");
  std::optional<double> t;
  for (int k = 0; k < 100; ++k) {
    t = cpu_time_s(busy.pid());
    if (t && *t >= 0.05) break;
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(t.has_value());
  EXPECT_GE(*t, 0.05);
  EXPECT_LT(*t, 60.0);
  busy.stop();
  EXPECT_FALSE(cpu_time_s(busy.pid()).has_value());
}

TEST(FindProgram, PathsNamesAndMisses) {
  EXPECT_EQ(find_program("/bin/sh"), fs::path("/bin/sh"));
  EXPECT_TRUE(find_program("sh").has_value());
  EXPECT_FALSE(find_program("papertrack-no-such-program").has_value());
  EXPECT_FALSE(find_program("/bin/no-such-program").has_value());
}

TEST(LaunchPlan, ParsesServicesHostsAndSubstitutions) {
  const auto plan = launch_plan_from_json(R"({
    "name": "two hosts",
    "env": {"CYCLONEDDS_URI": "file://${plan_dir}/dds.xml"},
    "services": [
      {"name": "a", "program": "papertrack-capture", "args": ["--rig", "${plan_dir}/rig"]},
      {"name": "b", "host": "h2", "program": "papertrack-modeller", "restart": "never"}]})",
                                          "/etc/plans");
  EXPECT_EQ(plan.name, "two hosts");
  EXPECT_EQ(plan.env.at("CYCLONEDDS_URI"), "file:///etc/plans/dds.xml");
  ASSERT_EQ(plan.services.size(), 2u);
  EXPECT_EQ(plan.services[0].host, "local");
  EXPECT_EQ(plan.services[0].args, (std::vector<std::string>{"--rig", "/etc/plans/rig"}));
  EXPECT_EQ(plan.services[0].restart, RestartPolicy::kOnFailure);
  EXPECT_EQ(plan.services[1].restart, RestartPolicy::kNever);
  EXPECT_EQ(plan.for_host("h2").size(), 1u);
  EXPECT_TRUE(plan.for_host("h3").empty());
}

TEST(LaunchPlan, BadPlansAreClearErrors) {
  const auto expect_error = [](const std::string& text, const std::string& expected) {
    try {
      launch_plan_from_json(text, "/p");
      ADD_FAILURE() << "no error for " << text;
    } catch (const LaunchError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  expect_error("{", "not valid JSON");
  expect_error("1e99999", "not valid JSON");  // a number overflow (found by fuzz_launch_plan)
  expect_error("[]", "expected a JSON object");
  expect_error(R"({"services": []})", "\"services\" must be a non-empty array");
  expect_error(R"({"services": [{"program": "x"}]})", "services[0]: \"name\" missing");
  expect_error(R"({"services": [{"name": "a"}]})", "services[0]: \"program\" missing");
  expect_error(R"({"services": [{"name": "a", "program": "x"}, {"name": "a", "program": "y"}]})",
               "duplicate service name 'a'");
  expect_error(R"({"services": [{"name": "a", "program": "x", "restart": "sometimes"}]})",
               "\"restart\" must be never, on-failure or always");
  expect_error(R"({"services": [{"name": "a", "program": "x", "args": [1]}]})",
               "\"args\" must be an array of strings");
  expect_error(R"({"env": {"A": 1}, "services": [{"name": "a", "program": "x"}]})",
               "env A: must be a string");
}

TEST(LaunchPlan, AFileThatCannotBeReadNamesTheFile) {
  try {
    read_launch_plan("/nonexistent/plan.json");
    FAIL() << "no error";
  } catch (const LaunchError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/plan.json: cannot read");
  }
}

ServiceSpec service(const std::string& name, const std::string& script, RestartPolicy restart) {
  return {name, "local", "/bin/sh", {"-c", script}, restart};
}

TEST(Supervisor, RestartsByPolicyAndGivesUp) {
  SupervisorOptions options;
  options.restart_delay = 10ms;
  options.max_restarts = 2;
  Supervisor supervisor({service("fails", "exit 1", RestartPolicy::kOnFailure),
                         service("succeeds", "exit 0", RestartPolicy::kOnFailure),
                         service("runs", "sleep 60", RestartPolicy::kNever)},
                        options);
  supervisor.start();
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (std::chrono::steady_clock::now() < deadline) {
    supervisor.poll();
    const auto s = supervisor.status();
    if (s[0].given_up && s[1].given_up) break;
    std::this_thread::sleep_for(5ms);
  }
  const auto s = supervisor.status();
  EXPECT_TRUE(s[0].given_up);
  EXPECT_EQ(s[0].restarts, 2);
  EXPECT_EQ(s[0].last_exit, 1);
  EXPECT_TRUE(s[1].given_up);  // exit 0 is not a failure
  EXPECT_EQ(s[1].restarts, 0);
  EXPECT_TRUE(s[2].running);
  EXPECT_TRUE(supervisor.active());
  supervisor.stop();
  EXPECT_FALSE(supervisor.active());
  EXPECT_FALSE(supervisor.status()[2].running);
}

TEST(Supervisor, AMissingProgramIsNamedBeforeAnythingStarts) {
  try {
    Supervisor supervisor({{"capture", "local", "papertrack-no-such-service", {}, {}}});
    FAIL() << "no error";
  } catch (const SpawnError& e) {
    EXPECT_NE(std::string(e.what()).find("service capture: program 'papertrack-no-such-service' "
                                         "not found"),
              std::string::npos)
        << e.what();
  }
}

TEST(Supervisor, RestartOnDemandStartsAFreshProcess) {
  Supervisor supervisor({service("s", "sleep 60", RestartPolicy::kNever)});
  supervisor.start();
  const pid_t first = supervisor.status()[0].pid;
  supervisor.restart("s");
  const pid_t second = supervisor.status()[0].pid;
  EXPECT_NE(first, second);
  EXPECT_FALSE(pid_alive(first));
  EXPECT_TRUE(pid_alive(second));
  EXPECT_THROW(supervisor.restart("other"), SpawnError);
}

TEST(StopSignal, SigintBecomesARequestAndWakesTheWaiter) {
  StopSignal stop;
  EXPECT_THROW(StopSignal(), std::logic_error);  // one per process
  EXPECT_FALSE(stop.requested());
  EXPECT_FALSE(stop.wait_for(10ms));
  std::thread raiser([] {
    std::this_thread::sleep_for(50ms);
    ::kill(::getpid(), SIGINT);
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(stop.wait_for(5s));
  EXPECT_LT(std::chrono::steady_clock::now() - start, 3s);  // woken, not timed out
  raiser.join();
  EXPECT_EQ(stop.signal_number(), SIGINT);
}

}  // namespace
}  // namespace papertrack::process
