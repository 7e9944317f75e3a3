#include "papertrack/camera/preloaded_source.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace papertrack::camera {

PreloadedSource::PreloadedSource(std::unique_ptr<FrameSource> source, int frame_count,
                                 double rate_hz)
    : pacer_(rate_hz) {
  if (!source) throw std::invalid_argument("PreloadedSource: no source");
  if (frame_count < 1) throw std::invalid_argument("PreloadedSource: frame_count must be >= 1");
  if (!std::isfinite(rate_hz) || rate_hz <= 0)
    throw std::invalid_argument("PreloadedSource: the rate must be positive and finite");
  while (static_cast<int>(frames_.size()) < frame_count) {
    std::optional<Frame> frame = source->next();
    if (!frame) break;
    frames_.push_back(std::move(*frame));
  }
  if (frames_.empty()) throw FrameSourceError(source->describe() + ": no frame to preload");
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g Hz", rate_hz);
  description_ = source->describe() + ", preloaded " + std::to_string(frames_.size()) +
                 " frames, played back and forth at " + rate;
}

std::optional<Frame> PreloadedSource::next() {
  const std::int64_t k = next_frame_++;
  pacer_.wait_until_due(k);
  // 0, 1, .., n-1, n-2, .., 1: a period of 2 (n - 1) frames (1 for a single frame).
  const auto n = static_cast<std::int64_t>(frames_.size());
  const std::int64_t period = std::max<std::int64_t>(2 * (n - 1), 1);
  const std::int64_t phase = k % period;
  const std::int64_t held = phase < n ? phase : period - phase;
  Frame frame = frames_[static_cast<std::size_t>(held)];  // shares the image
  frame.frame_number = k;
  frame.capture_time_s = steady_clock_s();
  return frame;
}

}  // namespace papertrack::camera
