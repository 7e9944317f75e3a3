#pragma once
// SIGINT and SIGTERM stop a WaitsetLoop (or call a function) cleanly: signals are turned into
// a request by papertrack::process::StopSignal, and a watcher thread triggers the loop's guard
// condition (setting a guard is not async-signal-safe, so never from the handler). One per
// process; it must be destroyed before the loop it stops.

#include <atomic>
#include <functional>
#include <thread>

#include "papertrack/dds/waitset.hpp"
#include "papertrack/process/stop_signal.hpp"

namespace papertrack::dds {

class SignalShutdown {
 public:
  /// on_signal(signal_number) runs on the watcher thread when SIGINT or SIGTERM arrives.
  explicit SignalShutdown(std::function<void(int)> on_signal);
  /// Stops `loop` on SIGINT or SIGTERM.
  explicit SignalShutdown(WaitsetLoop& loop);
  ~SignalShutdown();
  SignalShutdown(const SignalShutdown&) = delete;
  SignalShutdown& operator=(const SignalShutdown&) = delete;

  /// True once a signal arrived; its number (0 before).
  bool received() const { return signal_ != 0; }
  int signal_number() const { return signal_; }

 private:
  process::StopSignal stop_;
  std::atomic<bool> quitting_{false};
  std::atomic<int> signal_{0};
  std::function<void(int)> on_signal_;
  std::thread watcher_;
};

}  // namespace papertrack::dds
