#pragma once
// Asserts a participant's liveliness at a fixed period from a thread of its own, for writers with
// manual-by-participant liveliness (Qos::manual_liveliness): Paper3D's modellers (docs/dds.md,
// "Hot standby"). A thread of its own, so that a slow model update never makes the writer look
// dead; it stops with the process (SIGKILL, SIGSTOP) or its link, which is what readers must see.

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "papertrack/dds/domain.hpp"

namespace papertrack::dds {

class LivelinessAsserter {
 public:
  LivelinessAsserter(const Participant& participant, std::chrono::milliseconds period);
  ~LivelinessAsserter();
  LivelinessAsserter(const LivelinessAsserter&) = delete;
  LivelinessAsserter& operator=(const LivelinessAsserter&) = delete;

 private:
  Participant participant_;  // kept alive while asserting
  std::chrono::milliseconds period_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;  // last: started when the rest is ready
};

}  // namespace papertrack::dds
