#include "papertrack/dds/liveliness.hpp"

#include <dds/dds.h>

namespace papertrack::dds {

LivelinessAsserter::LivelinessAsserter(const Participant& participant,
                                       std::chrono::milliseconds period)
    : participant_(participant), period_(period), thread_([this] {
        std::unique_lock lock(mutex_);
        while (!stop_) {
          dds_assert_liveliness(participant_.handle());
          wake_.wait_for(lock, period_, [this] { return stop_; });
        }
      }) {}

LivelinessAsserter::~LivelinessAsserter() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

}  // namespace papertrack::dds
