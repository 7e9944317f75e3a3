#pragma once
// A source read one frame ahead on a thread of its own: the next frame is grabbed (rendered,
// decoded, read out of the device) while the consumer works on the last, as a camera exposes the
// next frame while the host processes the one before. The capture service wraps every source in
// one, so that detection never waits for a grab that could have happened meanwhile.
//
// The grab thread can run at a lower priority than the consumer (nice_increment): a synthetic
// camera's render stands in for work a real camera does in its own hardware, and must take only
// the CPU that detection and modelling leave, not delay them.

#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "papertrack/camera/frame_source.hpp"

namespace papertrack::camera {

struct ReadAheadOptions {
  /// Added to the grab thread's niceness (Linux, per thread); 0 keeps the consumer's. Only
  /// raising is possible without privileges; must be in [0, 19].
  int nice_increment = 0;
};

class ReadAheadSource final : public FrameSource {
 public:
  /// Starts the grab thread. Throws std::invalid_argument for no source or a nice_increment
  /// outside [0, 19].
  explicit ReadAheadSource(std::unique_ptr<FrameSource> source, ReadAheadOptions options = {});
  /// Stops the grab thread; waits for a grab in progress to end (at most what one frame of the
  /// wrapped source takes, or until its own stop condition for a source that waits for data).
  ~ReadAheadSource() override;
  ReadAheadSource(const ReadAheadSource&) = delete;
  ReadAheadSource& operator=(const ReadAheadSource&) = delete;

  /// The wrapped source's frames in order, none dropped: the one grabbed ahead, else waits for
  /// it. Nothing at the end of the stream. Rethrows the wrapped source's error (once; nothing
  /// after it).
  std::optional<Frame> next() override;
  /// The wrapped source's, with ", read ahead" (and the niceness when raised).
  std::string describe() const override;
  double nominal_rate_hz() const override { return rate_hz_; }

  /// The niceness the grab thread runs at, once it has started (nullopt before, or where it
  /// could not be read).
  std::optional<int> grab_thread_nice() const;

 private:
  void grab_loop();

  std::unique_ptr<FrameSource> source_;  // used by the grab thread alone once it runs
  ReadAheadOptions options_;
  std::string description_;
  double rate_hz_ = 0.0;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<Frame> ahead_;  // grabbed, not yet taken
  bool ended_ = false;          // the source said end of stream, or threw
  std::exception_ptr error_;    // what it threw, until next() rethrows it
  bool stopping_ = false;
  std::optional<int> nice_;
  std::thread thread_;  // last: started once everything it uses exists
};

}  // namespace papertrack::camera
