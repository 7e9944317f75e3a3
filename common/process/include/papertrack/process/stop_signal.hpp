#pragma once
// SIGINT and SIGTERM as a request to stop: while a StopSignal lives, those signals set a flag
// (and wake whoever waits on it) instead of killing the process, so that a service or the
// launcher can stop its work, its children and its DDS entities cleanly. One per process.

#include <atomic>
#include <chrono>

namespace papertrack::process {

class StopSignal {
 public:
  /// Installs the handlers; throws std::logic_error if another StopSignal lives.
  StopSignal();
  /// Restores the previous handlers.
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  /// True once SIGINT or SIGTERM arrived (or request() was called).
  bool requested() const;
  /// The signal that arrived (0 for request()); meaningful once requested().
  int signal_number() const;
  /// Asks to stop from inside the program (e.g. a --duration that ran out).
  void request();
  /// Sleeps until a stop is requested or `timeout` passes; true when requested.
  bool wait_for(std::chrono::milliseconds timeout) const;
};

}  // namespace papertrack::process
