#pragma once
// The system of the hot-standby measurements (issue 13), one definition for the CI test
// (tests/integration/test_standby.cpp) and the harness (bench/standby_failover.cpp): a moving
// sheet (papertrack-sim run, scenario "bend_grow" looped: flat to a valley and back, the demo's),
// five synthetic captures, and two modellers fed by every Paper2D: "modeller" (ownership strength
// 100, the primary) and "standby" (50); this process is an independent subscriber of Paper3D
// (Paper3DWatch). On loopback, or across four network namespaces (VirtualHosts: world and captures
// on host 0, the primary on host 1, the standby on host 2, this subscriber on host 3, unicast DDS
// between them). The supervisor restarts nothing: fault() kills, stops or cuts the primary and
// recover() undoes it. Needs PAPERTRACK_BINARY_DIR (the build tree whose services/ it runs).

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "papertrack/dds/domain.hpp"
#include "papertrack/process/supervisor.hpp"
#include "support/paper3d_watch.hpp"
#include "support/virtual_hosts.hpp"

namespace papertrack::testing {

enum class Fault { kKill, kStop, kCut };

inline const char* fault_name(Fault f) {
  return f == Fault::kKill ? "SIGKILL" : f == Fault::kStop ? "SIGSTOP" : "link cut";
}

struct StandbySystemOptions {
  int domain = 0;
  std::string model = "softmax";
  std::string rate_hz = "15";
  bool standby = true;            // false: the primary alone (what the standby costs)
  bool hosts = false;             // across network namespaces (root); else loopback
  int net = 78;                   // hosts: 10.<net>.0.0/24
  std::filesystem::path log_dir;  // each service's output: <name>.log
  /// On loopback: the DDS configuration of every service and the subscriber (a variant of
  /// deploy/dds/loopback.xml, e.g. with Cyclone's packet loss; bench/endurance); empty: that file.
  std::filesystem::path loopback_config;
};

inline std::string service_program(const std::string& folder) {
  return std::string(PAPERTRACK_BINARY_DIR) + "/services/" + folder + "/papertrack-" + folder;
}

class StandbySystem {
 public:
  static constexpr int kPrimaryHost = 1;
  static constexpr int kSubscriberHost = 3;

  explicit StandbySystem(const StandbySystemOptions& o) : options_(o) {
    std::vector<std::string> configs;  // per host (hosts) or one loopback file
    if (o.hosts) {
      hosts_ = std::make_unique<VirtualHosts>(4, o.net);
      std::vector<std::string> peers;
      for (int k = 0; k < hosts_->size(); ++k)
        peers.push_back(hosts_->address(k));
      for (int k = 0; k < hosts_->size(); ++k) {
        const auto file = o.log_dir / ("host" + std::to_string(k) + ".xml");
        std::ofstream(file) << dds::render_unicast_config(dds::unicast_config_template(),
                                                          hosts_->address(k), peers);
        configs.push_back(file.string());
      }
    }
    const std::string loopback =
        o.loopback_config.empty() ? std::string(PAPERTRACK_SOURCE_DIR) + "/deploy/dds/loopback.xml"
                                  : o.loopback_config.string();
    auto service = [&](const std::string& name, int host, const std::string& folder,
                       std::vector<std::string> args) {
      args.insert(args.end(), {"--domain", std::to_string(o.domain), "--config",
                               o.hosts ? configs[host] : loopback});
      process::ServiceSpec spec{name, "local", service_program(folder), args,
                                process::RestartPolicy::kNever};
      if (o.hosts) {  // ip netns exec <host> program args...
        std::vector<std::string> prefix = hosts_->exec_prefix(host);
        spec.program = prefix.front();
        prefix.erase(prefix.begin());
        prefix.push_back(service_program(folder));
        spec.args.insert(spec.args.begin(), prefix.begin(), prefix.end());
      }
      return spec;
    };
    std::vector<process::ServiceSpec> s;
    s.push_back(service(
        "sim", 0, "sim",
        {"run", "--scenario", "bend_grow", "--loop", "--seed", "5", "--status-period", "0"}));
    for (int c = 0; c < 5; ++c)
      s.push_back(service("capture-cam" + std::to_string(c), 0, "capture",
                          {"--camera", "cam" + std::to_string(c), "--source", "synthetic", "--rate",
                           o.rate_hz, "--status-period", "0"}));
    s.push_back(
        service("modeller", kPrimaryHost, "modeller",
                {"--model", o.model, "--ownership-strength", "100", "--status-period", "1"}));
    if (o.standby)
      s.push_back(
          service("standby", 2, "modeller",
                  {"--model", o.model, "--ownership-strength", "50", "--status-period", "1"}));
    process::SupervisorOptions supervision;
    supervision.log_dir = o.log_dir;
    supervision.stop_grace = std::chrono::milliseconds(2000);
    supervisor_ = std::make_unique<process::Supervisor>(std::move(s), supervision);
    supervisor_->start();
    // This process's subscriber: on host 3 (its DDS threads start there), or on loopback.
    if (o.hosts) entered_ = std::make_unique<VirtualHosts::Entered>(*hosts_, kSubscriberHost);
    domain_ = std::make_shared<dds::Domain>(
        o.hosts ? dds::DomainConfig::from_file(o.domain, configs[kSubscriberHost])
        : o.loopback_config.empty() ? dds::DomainConfig::loopback(o.domain)
                                    : dds::DomainConfig::from_file(o.domain, o.loopback_config));
    participant_ = std::make_unique<dds::Participant>(domain_, "standby subscriber");
    watch_ = std::make_unique<Paper3DWatch>(*participant_, markers::SheetLayout::make({}));
  }
  ~StandbySystem() {
    if (auto* primary = supervisor_->child("modeller"))
      primary->signal(SIGCONT);  // a stopped process cannot take SIGTERM
    if (hosts_ && cut_) hosts_->restore(kPrimaryHost);
    watch_.reset();
    participant_.reset();
    domain_.reset();
    entered_.reset();
    supervisor_->stop();
    hosts_.reset();  // removes the namespaces
  }
  StandbySystem(const StandbySystem&) = delete;
  StandbySystem& operator=(const StandbySystem&) = delete;

  Paper3DWatch& watch() { return *watch_; }
  process::Supervisor& supervisor() { return *supervisor_; }
  const std::shared_ptr<dds::Domain>& domain() const { return domain_; }

  /// The primary's fault, as the subscriber saw it during `observe`.
  Failover fault(Fault f, std::chrono::milliseconds observe = std::chrono::milliseconds(1500)) {
    process::ChildProcess* primary = supervisor_->child("modeller");
    if (primary == nullptr && f != Fault::kCut) return {};
    const std::int64_t at = dds::now_ns();
    if (f == Fault::kKill) primary->signal(SIGKILL);
    if (f == Fault::kStop) primary->signal(SIGSTOP);
    if (f == Fault::kCut) {
      hosts_->cut(kPrimaryHost);
      cut_ = true;
    }
    std::this_thread::sleep_for(observe);
    return watch_->failover(at, dds::now_ns());
  }

  /// Undoes the fault (restart, SIGCONT, link restored) and waits until the primary owns
  /// Paper3D again: its incarnation (new after a kill), or 0 when it did not within `timeout`.
  std::uint64_t recover(Fault f, const Failover& failover,
                        std::chrono::milliseconds timeout = std::chrono::milliseconds(15000)) {
    if (f == Fault::kKill) {
      if (auto* primary = supervisor_->child("modeller"))
        primary->wait_for(std::chrono::seconds(3));
      supervisor_->restart("modeller");
    }
    if (f == Fault::kStop) supervisor_->child("modeller")->signal(SIGCONT);
    if (f == Fault::kCut) {
      hosts_->restore(kPrimaryHost);
      cut_ = false;
    }
    return watch_->wait_for_steady_owner(failover.to, 20, timeout);
  }

 private:
  StandbySystemOptions options_;
  std::unique_ptr<VirtualHosts> hosts_;
  std::unique_ptr<process::Supervisor> supervisor_;
  std::unique_ptr<VirtualHosts::Entered> entered_;
  std::shared_ptr<dds::Domain> domain_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<Paper3DWatch> watch_;
  bool cut_ = false;
};

}  // namespace papertrack::testing
