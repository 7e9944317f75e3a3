// Three hosts on one machine (network namespaces joined by veth links to a bridge, addresses of
// the test's own: tests/support/virtual_hosts.hpp), each service with the multi-host unicast
// configuration (deploy/dds/multihost-unicast.xml.in: its own address, the three hosts as peers,
// no multicast): the world and five captures on host 0, the modeller on host 1, the monitor on
// host 2, the task controller on host 3 (its TaskState reaches the monitor). Topics flow across;
// the modeller's link is cut and restored, and Paper3D reaches the monitor again within 2 s
// without a restart. Every namespace is removed, also on failure.
// Domain 190 (inside the test's own namespaces: no clash with other tests' ports).

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "papertrack/dds/domain.hpp"
#include "papertrack/process/child_process.hpp"
#include "support/scratch.hpp"
#include "support/virtual_hosts.hpp"

namespace papertrack {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

constexpr int kDomain = 190;
constexpr int kNet = 77;  // 10.77.0.0/24, inside the test's namespaces only

// Counts the Paper3D samples the monitor echoes (one JSON object per line, ~20 kB each) that carry
// a tracked model: initialised and not stale (the modeller's first samples, before any detection,
// are neither). Reads only what was appended since the last call, so polling it stays cheap.
class TrackedSamples {
 public:
  explicit TrackedSamples(fs::path file) : file_(std::move(file)) {}

  int count() {
    std::ifstream in(file_);
    in.seekg(offset_);
    for (std::string line; std::getline(in, line);) {
      if (in.eof()) break;  // a line still being written: read it again next time
      offset_ += static_cast<std::streamoff>(line.size()) + 1;
      const auto sample = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
      if (sample.is_discarded() || !sample.contains("data")) continue;
      const auto& data = sample["data"];
      count_ += data.value("initialised", false) && !data.value("stale", true) ? 1 : 0;
    }
    return count_;
  }

  /// Waits until more than `from` were echoed; how long it took, or nothing.
  std::optional<Clock::duration> grows_within(int from, Clock::duration limit) {
    const auto start = Clock::now();
    while (Clock::now() - start < limit) {
      if (count() > from) return Clock::now() - start;
      std::this_thread::sleep_for(20ms);
    }
    return std::nullopt;
  }

 private:
  fs::path file_;
  std::streamoff offset_ = 0;
  int count_ = 0;
};

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class MultiHost : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!testing::VirtualHosts::available())
      GTEST_SKIP() << "network namespaces need root and iproute2";
    dir_ = testing::scratch_dir("multihost");
    hosts_ = std::make_unique<testing::VirtualHosts>(4, kNet);
    std::vector<std::string> peers;
    for (int k = 0; k < hosts_->size(); ++k)
      peers.push_back(hosts_->address(k));
    for (int k = 0; k < hosts_->size(); ++k) {
      const fs::path config = dir_ / ("host" + std::to_string(k) + ".xml");
      std::ofstream(config) << dds::render_unicast_config(dds::unicast_config_template(),
                                                          hosts_->address(k), peers);
      configs_.push_back(config.string());
    }
  }
  void TearDown() override {
    for (auto it = children_.rbegin(); it != children_.rend(); ++it)
      it->stop(2000ms);
    children_.clear();
    hosts_.reset();  // removes the namespaces
  }

  // Runs `program args...` on host k with its configuration; output to DIR/<log>.log.
  process::ChildProcess& start(int k, const std::string& program, std::vector<std::string> args,
                               const std::string& log) {
    process::SpawnOptions options;
    options.argv = hosts_->exec_prefix(k);
    options.argv.push_back(std::string(PAPERTRACK_BINARY_DIR) + "/services/" + program);
    options.argv.insert(options.argv.end(), args.begin(), args.end());
    for (const std::string& a :
         {std::string("--domain"), std::to_string(kDomain), std::string("--config"), configs_[k]})
      options.argv.push_back(a);
    options.stdout_path = dir_ / (log + ".log");
    options.stderr_path = dir_ / (log + ".err");
    children_.push_back(process::ChildProcess::spawn(options));
    return children_.back();
  }

  fs::path dir_;
  std::unique_ptr<testing::VirtualHosts> hosts_;
  std::vector<std::string> configs_;
  std::vector<process::ChildProcess> children_;
};

TEST_F(MultiHost, TopicsFlowAcrossHostsAndRecoverFromACutLink) {
  start(0, "sim/papertrack-sim", {"run", "--scenario", "flat", "--seed", "2"}, "sim");
  for (int c = 0; c < 5; ++c)
    start(0, "capture/papertrack-capture",
          {"--camera", "cam" + std::to_string(c), "--source", "synthetic", "--rate", "5"},
          "capture" + std::to_string(c));
  start(1, "modeller/papertrack-modeller", {"--model", "softmax"}, "modeller");
  start(2, "monitor/papertrack-monitor", {"echo", "Paper3D", "--json"}, "monitor");
  start(3, "task/papertrack-task", {"--status-period", "1", "--wait-timeout", "600"}, "task");
  TrackedSamples echoed(dir_ / "monitor.log");

  // Paper2D crosses from host 0 to host 1, Paper3D from host 1 to host 2.
  const auto first = echoed.grows_within(0, 40s);
  ASSERT_TRUE(first) << "no tracked Paper3D reached the monitor's host\nmodeller: "
                     << read_text(dir_ / "modeller.err") << read_text(dir_ / "modeller.log")
                     << "\nmonitor: " << read_text(dir_ / "monitor.err");

  // The monitor on host 2 lists the services of the other hosts, and echoes the controller's
  // state from host 3 (it waits for a sheet: there is no robot).
  const auto monitor_once = [&](std::vector<std::string> args, const std::string& out) {
    process::SpawnOptions options;
    options.argv = hosts_->exec_prefix(2);
    options.argv.push_back(std::string(PAPERTRACK_BINARY_DIR) +
                           "/services/monitor/papertrack-monitor");
    args.insert(args.end(), {"--domain", std::to_string(kDomain), "--config", configs_[2]});
    options.argv.insert(options.argv.end(), args.begin(), args.end());
    options.stdout_path = dir_ / out;
    auto monitor = process::ChildProcess::spawn(options);
    EXPECT_EQ(monitor.wait_for(20s), 0) << read_text(dir_ / out);
    return read_text(dir_ / out);
  };
  {
    const std::string text = monitor_once({"list", "--json", "--duration", "3"}, "list.json");
    EXPECT_NE(text.find("papertrack-modeller"), std::string::npos) << text.substr(0, 2000);
    EXPECT_NE(text.find("papertrack-capture"), std::string::npos) << text.substr(0, 2000);
    EXPECT_NE(text.find("papertrack-task"), std::string::npos) << text.substr(0, 2000);
    const std::string task = monitor_once(
        {"echo", "TaskState", "--json", "--count", "1", "--duration", "10"}, "task_state.json");
    EXPECT_NE(task.find("\"leaf_state\":\"wait_sheet\""), std::string::npos)
        << task << read_text(dir_ / "task.log");
  }

  // Cut the modeller's host off: Paper3D stops.
  hosts_->cut(1);
  std::this_thread::sleep_for(700ms);  // what was in flight has landed
  const int at_cut = echoed.count();
  EXPECT_FALSE(echoed.grows_within(at_cut, 2500ms)) << "Paper3D arrived across a cut link";

  // Restore it: Paper3D flows again within 2 s, with no process restarted.
  const int before = echoed.count();
  hosts_->restore(1);
  const auto recovered = echoed.grows_within(before, 10s);
  ASSERT_TRUE(recovered) << "no Paper3D after the link came back";
  EXPECT_LT(*recovered, 2s) << "recovery took " << std::chrono::duration<double>(*recovered).count()
                            << " s";
  for (auto& child : children_)
    EXPECT_TRUE(child.running()) << "a service exited";
  std::printf("recovered after %.3f s\n", std::chrono::duration<double>(*recovered).count());
}

}  // namespace
}  // namespace papertrack
