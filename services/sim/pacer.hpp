#pragma once
// The fixed rate of papertrack-sim run's loops (scenario and robot): waits for the next period,
// or until a stop is requested. Behind schedule, it starts the next period now (no burst to
// catch up).

#include <chrono>
#include <thread>

#include "papertrack/process/stop_signal.hpp"

namespace papertrack::sim_tool {

class Pacer {
 public:
  using Clock = std::chrono::steady_clock;
  Pacer(Clock::time_point start, double rate_hz)
      : next_(start),
        period_(std::chrono::duration_cast<Clock::duration>(
            std::chrono::duration<double>(1.0 / rate_hz))) {}

  void wait(process::StopSignal& stop) {
    next_ += period_;
    const auto after = Clock::now();
    if (next_ < after) next_ = after;
    // wait_for has millisecond resolution: the rest of the period by a short sleep.
    if (!stop.wait_for(std::chrono::duration_cast<std::chrono::milliseconds>(next_ - after)))
      std::this_thread::sleep_until(next_);
  }

 private:
  Clock::time_point next_;
  Clock::duration period_;
};

}  // namespace papertrack::sim_tool
