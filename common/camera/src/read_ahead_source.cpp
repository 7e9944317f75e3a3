#include "papertrack/camera/read_ahead_source.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <stdexcept>
#include <utility>

namespace papertrack::camera {
namespace {

/// Raises the calling thread's niceness (on Linux setpriority of a thread id is per thread);
/// its niceness afterwards, nullopt when it cannot be read.
std::optional<int> raise_thread_nice(int increment) {
  const auto tid = static_cast<id_t>(gettid());
  errno = 0;
  const int current = getpriority(PRIO_PROCESS, tid);
  if (errno != 0) return std::nullopt;
  if (increment > 0) setpriority(PRIO_PROCESS, tid, std::min(current + increment, 19));
  errno = 0;
  const int now = getpriority(PRIO_PROCESS, tid);
  return errno == 0 ? std::optional<int>(now) : std::nullopt;
}

}  // namespace

ReadAheadSource::ReadAheadSource(std::unique_ptr<FrameSource> source, ReadAheadOptions options)
    : source_(std::move(source)), options_(options) {
  if (!source_) throw std::invalid_argument("ReadAheadSource: no source");
  if (options_.nice_increment < 0 || options_.nice_increment > 19)
    throw std::invalid_argument("ReadAheadSource: nice_increment must be in [0, 19]");
  // Asked of the source now: once the thread runs, it is the thread's alone.
  description_ = source_->describe() + ", read ahead";
  if (options_.nice_increment > 0)
    description_ += " at nice +" + std::to_string(options_.nice_increment);
  rate_hz_ = source_->nominal_rate_hz();
  thread_ = std::thread([this] { grab_loop(); });
}

ReadAheadSource::~ReadAheadSource() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void ReadAheadSource::grab_loop() {
  const std::optional<int> nice = raise_thread_nice(options_.nice_increment);
  {
    std::lock_guard lock(mutex_);
    nice_ = nice;
  }
  for (;;) {
    {
      // One frame ahead: the next grab starts once the consumer has taken the last.
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return stopping_ || !ahead_; });
      if (stopping_) return;
    }
    std::optional<Frame> frame;
    std::exception_ptr error;
    try {
      frame = source_->next();
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard lock(mutex_);
    if (frame) {
      ahead_ = std::move(frame);
    } else {
      ended_ = true;
      error_ = error;
    }
    changed_.notify_all();
    if (ended_) return;
  }
}

std::optional<Frame> ReadAheadSource::next() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return ahead_ || ended_; });
  if (ahead_) {
    std::optional<Frame> frame = std::move(ahead_);
    ahead_.reset();
    changed_.notify_all();
    return frame;
  }
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  return std::nullopt;
}

std::string ReadAheadSource::describe() const {
  return description_;
}

std::optional<int> ReadAheadSource::grab_thread_nice() const {
  std::lock_guard lock(mutex_);
  return nice_;
}

}  // namespace papertrack::camera
