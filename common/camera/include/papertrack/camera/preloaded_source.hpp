#pragma once
// A source's first frames held in memory and played at a fixed rate, forwards and back again: a
// camera whose frames cost the host nothing to grab, as a real camera's (exposure and read-out
// happen in its own hardware). For measuring the pipeline alone on a machine that would otherwise
// also render or decode every frame (papertrack-capture --preload). Back and forth rather than
// round and round, so that what the camera films moves on smoothly and never jumps back to the
// first frame (a jump no real sheet makes, which would cost the models a re-seed).

#include <memory>
#include <string>
#include <vector>

#include "papertrack/camera/frame_source.hpp"
#include "papertrack/camera/pacing.hpp"

namespace papertrack::camera {

class PreloadedSource final : public FrameSource {
 public:
  /// Reads up to `frame_count` frames of `source` now (as fast as it delivers them) and then plays
  /// them at `rate_hz`: 0, 1, .., n-1, n-2, .., 1, 0, 1, .. Throws std::invalid_argument for no
  /// source, frame_count < 1 or a rate that is not positive and finite, FrameSourceError when the
  /// source has no frame at all (and what the source throws).
  PreloadedSource(std::unique_ptr<FrameSource> source, int frame_count, double rate_hz);

  /// The held frames back and forth, forever, frame k due k / rate after the first
  /// (camera::Pacer). frame_number counts on through the turns; capture_time_s is the moment of
  /// delivery; stream_time_s and camera_id are the held frame's. The image is shared with the held
  /// frame: read it, do not write it.
  std::optional<Frame> next() override;
  /// The source's, with "preloaded N frames, played back and forth at R Hz".
  std::string describe() const override { return description_; }
  double nominal_rate_hz() const override { return pacer_.rate_hz(); }

  std::size_t frame_count() const { return frames_.size(); }

 private:
  std::vector<Frame> frames_;
  std::string description_;
  Pacer pacer_;
  std::int64_t next_frame_ = 0;
};

}  // namespace papertrack::camera
