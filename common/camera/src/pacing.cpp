#include "papertrack/camera/pacing.hpp"

#include <chrono>
#include <cmath>
#include <thread>

#include "papertrack/camera/frame_source.hpp"

namespace papertrack::camera {

Pacer::Pacer(double rate_hz) : rate_hz_(std::isfinite(rate_hz) && rate_hz > 0 ? rate_hz : 0.0) {}

void Pacer::wait_until_due(std::int64_t frame_number) {
  if (rate_hz_ <= 0) return;
  const double now_s = steady_clock_s();
  if (!started_) {
    started_ = true;
    first_frame_ = frame_number;
    start_s_ = now_s;
    return;
  }
  const double due_s = start_s_ + static_cast<double>(frame_number - first_frame_) / rate_hz_;
  if (now_s > due_s + 1.0 / rate_hz_) {
    // Behind by more than a period: this frame restarts the schedule (no catch-up burst).
    first_frame_ = frame_number;
    start_s_ = now_s;
    return;
  }
  if (due_s > now_s) {
    std::this_thread::sleep_for(std::chrono::duration<double>(due_s - now_s));
  }
}

}  // namespace papertrack::camera
