#pragma once
// One child process, owned: started with spawn(), stopped (SIGTERM, then SIGKILL after a grace
// period) by stop() or by the destructor, so that nothing a launcher or a test starts outlives it.
//
// The child runs in a process group of its own, and every signal goes to the whole group: a
// service that forks helpers, or a shell wrapper, is stopped whole. With die_with_parent the
// kernel also sends SIGTERM to the child if the owner dies without stopping it.

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace papertrack::process {

struct SpawnError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct SpawnOptions {
  /// argv[0] is the program: a path, or a name looked up in PATH.
  std::vector<std::string> argv;
  /// Variables set (or overridden) in the child's environment, on top of the owner's.
  std::vector<std::pair<std::string, std::string>> env;
  /// Where the child's output goes (appended); empty inherits the owner's.
  std::filesystem::path stdout_path;
  std::filesystem::path stderr_path;
  bool die_with_parent = true;
};

class ChildProcess {
 public:
  /// Starts the child. Throws SpawnError with a one-line reason when the program cannot be run
  /// (not found, not executable, an output file that cannot be opened).
  static ChildProcess spawn(const SpawnOptions& options);

  ChildProcess() = default;
  ~ChildProcess();
  ChildProcess(ChildProcess&& other) noexcept;
  ChildProcess& operator=(ChildProcess&& other) noexcept;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// The child's pid (also its process group id); -1 when there is none.
  pid_t pid() const { return pid_; }
  /// True while the child has not exited (reaps it without blocking when it has).
  bool running();
  /// Its exit status once it has exited: the exit code, or 128 + signal number.
  std::optional<int> exit_status() const { return status_; }
  /// Waits at most `timeout` for the child to exit; its exit status if it did.
  std::optional<int> wait_for(std::chrono::milliseconds timeout);
  /// Sends a signal to the child's process group (nothing when it has exited).
  void signal(int signal_number);
  /// SIGTERM to the group, up to `grace` to exit, then SIGKILL. Returns the exit status
  /// (-1 when there was no child).
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));

 private:
  explicit ChildProcess(pid_t pid) : pid_(pid) {}
  bool reap(bool block);

  pid_t pid_ = -1;
  std::optional<int> status_;
};

/// Where a papertrack program is: `name` itself when it contains a '/'; otherwise the first of
/// $PAPERTRACK_BIN_DIR/name, the running program's own folder, the build tree's
/// services/*/name beside it, and PATH. Nothing when it is found nowhere.
std::optional<std::filesystem::path> find_program(const std::string& name);

}  // namespace papertrack::process

namespace papertrack::process {

/// CPU time (user + system) a process has used so far, seconds, from /proc/PID/stat; nothing when
/// there is no such process. For the CPU per service that the demo and the benchmarks report.
std::optional<double> cpu_time_s(pid_t pid);

}  // namespace papertrack::process
