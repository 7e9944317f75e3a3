#pragma once
// Real-time playback: delivering frame k of a recorded stream k / rate after the first, as the
// camera did.

#include <cstdint>

namespace papertrack::camera {

/// Schedules frames at a fixed rate on steady_clock_s(). The first call to wait_until_due() starts
/// the schedule (it does not wait); frame k is then due at start + (k - first) / rate. A consumer
/// that falls behind by more than one period restarts the schedule at the late frame, so playback
/// slows down by the delay instead of bursting to catch up; no frame is dropped.
class Pacer {
 public:
  /// rate_hz <= 0 (or not finite): never waits.
  explicit Pacer(double rate_hz);

  /// Sleeps until frame `frame_number` is due; returns at once when it is late. Frame numbers
  /// may skip (a skipped file); they are expected to increase.
  void wait_until_due(std::int64_t frame_number);

  double rate_hz() const { return rate_hz_; }

 private:
  double rate_hz_ = 0.0;
  bool started_ = false;
  std::int64_t first_frame_ = 0;
  double start_s_ = 0.0;
};

}  // namespace papertrack::camera
