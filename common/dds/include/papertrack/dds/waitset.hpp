#pragma once
// An event loop on a waitset: readers' data is dispatched to handlers on the thread that runs
// the loop (never on Cyclone's receive thread: handlers may write), periodic ticks, and a guard
// condition that stops it from any thread (stop(), SignalShutdown).

#include <dds/dds.h>

#include <chrono>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "papertrack/dds/domain.hpp"
#include "papertrack/dds/topic.hpp"

namespace papertrack::dds {

class WaitsetLoop {
 public:
  explicit WaitsetLoop(const Participant& participant);
  ~WaitsetLoop();
  WaitsetLoop(const WaitsetLoop&) = delete;
  WaitsetLoop& operator=(const WaitsetLoop&) = delete;

  /// handler(const T&, const SampleInfo&) for every sample `reader` receives (taken with loans).
  /// The reader must outlive the loop's run().
  template <class T, class F>
  void on_data(Reader<T>& reader, F handler) {
    on_data(reader, std::move(handler), [] {});
  }
  /// As above, then batch_done() once after the samples one wake-up of the loop took together
  /// (when there was at least one): for a consumer that folds what arrived together into one
  /// result, as the modeller makes one model update of the frames that waited while it worked.
  template <class T, class F, class G>
  void on_data(Reader<T>& reader, F handler, G batch_done) {
    Reader<T>* r = &reader;
    attach(reader.handle(), [r, h = std::move(handler), d = std::move(batch_done)]() mutable {
      const std::size_t taken = r->take_all(h);
      if (taken > 0) d();
      return taken;
    });
  }
  /// tick() every `period` (first after one period), on the loop's thread.
  void every(std::chrono::nanoseconds period, std::function<void()> tick);

  /// Dispatches until stop(); rethrows what a handler throws (the loop is then stopped).
  void run();
  /// Dispatches until stop() or `duration` has passed; true when stopped by stop().
  bool run_for(std::chrono::nanoseconds duration);
  /// Ends run() on any thread; thread-safe and idempotent. A later run() returns at once.
  void stop();
  bool stopped() const;
  /// Samples dispatched so far.
  std::uint64_t dispatched() const { return dispatched_; }

 private:
  void attach(dds_entity_t reader, std::function<std::size_t()> take_all);
  bool dispatch_until(std::chrono::steady_clock::time_point end);

  struct Source {
    Entity condition;
    std::function<std::size_t()> take_all;
  };
  struct Timer {
    std::chrono::nanoseconds period;
    std::chrono::steady_clock::time_point next;
    std::function<void()> tick;
  };
  Participant participant_;
  Entity waitset_;
  Entity guard_;
  std::vector<Source> sources_;
  std::vector<Timer> timers_;
  std::uint64_t dispatched_ = 0;
};

}  // namespace papertrack::dds
