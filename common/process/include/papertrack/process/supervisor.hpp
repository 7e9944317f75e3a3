#pragma once
// Starts a set of services, watches them, restarts those whose policy says so, and stops them
// all: the engine of `papertrack launch` and of the demo. Single-threaded: the owner calls poll()
// from its loop.

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "papertrack/process/child_process.hpp"
#include "papertrack/process/launch_plan.hpp"

namespace papertrack::process {

struct SupervisorOptions {
  /// Added to every service's environment (a plan's "env").
  std::vector<std::pair<std::string, std::string>> env;
  /// Each service's stdout and stderr go to DIR/<name>.log; empty inherits the owner's.
  std::filesystem::path log_dir;
  std::chrono::milliseconds restart_delay{500};
  /// Restarts of one service before it is left down.
  int max_restarts = 5;
  std::chrono::milliseconds stop_grace{3000};
};

struct ServiceStatus {
  std::string name;
  pid_t pid = -1;
  bool running = false;
  int restarts = 0;
  std::optional<int> last_exit;
  bool given_up = false;  // down for good: policy or max_restarts
};

class Supervisor {
 public:
  /// Resolves every program (find_program) first: throws SpawnError naming the first that is
  /// not found, before anything is started.
  Supervisor(std::vector<ServiceSpec> services, SupervisorOptions options = {});
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  /// Starts every service in order. Throws SpawnError when one cannot be started (those
  /// already started are stopped again).
  void start();
  /// Reaps services that exited and restarts them per policy (after restart_delay). Returns one
  /// line per event ("capture-cam0 exited with 1; restart 1 of 5 in 500 ms").
  std::vector<std::string> poll();
  /// True while any service runs or waits for a restart.
  bool active() const;
  /// Stops every service, last started first.
  void stop();
  std::vector<ServiceStatus> status() const;
  /// Stops and starts one service now (tests, operators).
  void restart(const std::string& name);
  /// The running child of a service; nullptr when it is down or unknown.
  ChildProcess* child(const std::string& name);

 private:
  struct Slot {
    ServiceSpec spec;
    std::filesystem::path program;
    ChildProcess child;
    ServiceStatus status;
    std::optional<std::chrono::steady_clock::time_point> restart_at;
  };
  void launch(Slot& slot);

  std::vector<Slot> slots_;
  SupervisorOptions options_;
};

}  // namespace papertrack::process
