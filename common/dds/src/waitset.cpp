#include "papertrack/dds/waitset.hpp"

#include <algorithm>

namespace papertrack::dds {

WaitsetLoop::WaitsetLoop(const Participant& participant)
    : participant_(participant),
      waitset_(participant, check(dds_create_waitset(participant.handle()), "creating a waitset")),
      guard_(participant,
             check(dds_create_guardcondition(participant.handle()), "creating a guard condition")) {
  // Attach argument 0 is the guard; readers are 1..n.
  check(dds_waitset_attach(waitset_.handle(), guard_.handle(), 0), "attaching the guard");
}

WaitsetLoop::~WaitsetLoop() {
  for (const auto& s : sources_)
    dds_waitset_detach(waitset_.handle(), s.condition.handle());
  dds_waitset_detach(waitset_.handle(), guard_.handle());
}

void WaitsetLoop::attach(dds_entity_t reader, std::function<std::size_t()> take_all) {
  const dds_entity_t cond =
      check(dds_create_readcondition(reader, DDS_ANY_STATE), "creating a read condition");
  Source source{Entity(participant_, cond), std::move(take_all)};
  check(dds_waitset_attach(waitset_.handle(), cond, static_cast<dds_attach_t>(sources_.size() + 1)),
        "attaching a reader");
  sources_.push_back(std::move(source));
}

void WaitsetLoop::every(std::chrono::nanoseconds period, std::function<void()> tick) {
  if (period.count() <= 0) throw std::invalid_argument("WaitsetLoop::every: period must be > 0");
  timers_.push_back({period, std::chrono::steady_clock::now() + period, std::move(tick)});
}

void WaitsetLoop::stop() {
  dds_set_guardcondition(guard_.handle(), true);
}

bool WaitsetLoop::stopped() const {
  bool triggered = false;
  dds_read_guardcondition(guard_.handle(), &triggered);
  return triggered;
}

void WaitsetLoop::run() {
  dispatch_until(std::chrono::steady_clock::time_point::max());
}

bool WaitsetLoop::run_for(std::chrono::nanoseconds duration) {
  return dispatch_until(std::chrono::steady_clock::now() + duration);
}

bool WaitsetLoop::dispatch_until(std::chrono::steady_clock::time_point end) {
  std::vector<dds_attach_t> triggered(sources_.size() + 1);
  for (;;) {
    if (stopped()) return true;
    auto now = std::chrono::steady_clock::now();
    for (auto& t : timers_) {
      if (now >= t.next) {
        t.tick();
        // Catch up without a burst after a long handler.
        t.next += t.period;
        if (t.next < now) t.next = now + t.period;
      }
    }
    if (stopped()) return true;
    now = std::chrono::steady_clock::now();
    if (now >= end) return false;
    auto wake = end;
    for (const auto& t : timers_)
      wake = std::min(wake, t.next);
    // A tick may have run past its successor's time: never a negative timeout.
    const auto wait = std::max(std::chrono::nanoseconds(0),
                               std::chrono::duration_cast<std::chrono::nanoseconds>(wake - now));
    const dds_duration_t timeout =
        wake == std::chrono::steady_clock::time_point::max() ? DDS_INFINITY : wait.count();
    const dds_return_t n = check(
        dds_waitset_wait(waitset_.handle(), triggered.data(), triggered.size(), timeout), "wait");
    for (dds_return_t i = 0; i < n; ++i) {
      const auto index = static_cast<std::size_t>(triggered[i]);
      if (index == 0) continue;  // the guard: checked at the top
      try {
        dispatched_ += sources_[index - 1].take_all();
      } catch (...) {
        stop();
        throw;
      }
    }
  }
}

}  // namespace papertrack::dds
