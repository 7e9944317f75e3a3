#pragma once
// Paper3D as an independent subscriber sees it during a failover (issue 13): every tracked sample
// with its arrival time, the incarnation that wrote it and its surface error against the world's
// truth at the sample's data time. One definition of "silence" and "first standby samples" for
// the CI test (tests/integration/test_standby.cpp) and the measurement harness
// (bench/standby_failover.cpp). No gtest: the harness links it too.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "papertrack/dds/convert_paper3d.hpp"
#include "papertrack/dds/convert_world_state.hpp"
#include "papertrack/dds/incarnation.hpp"
#include "papertrack/dds/topic.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/dds/waitset.hpp"
#include "papertrack/evaluation/model_error.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace papertrack::testing {

/// One tracked (initialised, not stale) Paper3D as the subscriber took it.
struct Paper3DArrival {
  std::int64_t arrival_ns = 0;
  std::int64_t data_time_ns = 0;
  std::uint64_t incarnation = 0;  // the writer's random_id
  std::string host;
  double surface_rms_mm = std::numeric_limits<double>::quiet_NaN();  // NaN: no truth yet
  std::vector<std::string> cameras;  // the cameras whose frames the update took in
};

/// What one fault did to the subscriber's Paper3D.
struct Failover {
  double silence_ms = 0.0;  // the longest gap between arrivals around the fault
  std::uint64_t from = 0;   // the incarnation before the fault
  std::uint64_t to = 0;     // the first other incarnation after it (0: none came)
  std::string to_host;
  double to_after_fault_ms = 0.0;     // fault to the first sample of `to`
  double switch_gap_ms = 0.0;         // the sample before `to`'s first one to that one
  std::vector<double> first_rms_mm;   // surface error of `to`'s first samples
  std::vector<double> before_rms_mm;  // surface error of `from`'s samples in the 2 s before
};

/// Reads Paper3D (the topic's profile: exclusive ownership, so only the owner's samples) and
/// WorldState on a thread of its own, from construction to destruction.
class Paper3DWatch {
 public:
  Paper3DWatch(const dds::Participant& participant, markers::SheetLayout layout)
      : layout_(std::move(layout)),
        paper3d_topic_(participant),
        world_topic_(participant),
        paper3d_(participant, paper3d_topic_),
        world_(participant, world_topic_),
        loop_(participant) {
    loop_.on_data(world_, [this](const dds::WorldStateMsg& m, const dds::SampleInfo& info) {
      worlds_.emplace_back(info.source_time_ns, dds::to_sim_world(m).sheet);
      while (worlds_.size() > 200)
        worlds_.pop_front();
    });
    loop_.on_data(paper3d_, [this](const dds::Paper3DMsg& m, const dds::SampleInfo& info) {
      if (!m.initialised || m.stale) return;
      Paper3DArrival a;
      a.arrival_ns = info.arrival_ns;
      a.data_time_ns = m.data_time_ns;
      const dds::Incarnation incarnation = dds::incarnation_of(m.incarnation);
      a.incarnation = incarnation.random_id;
      a.host = incarnation.host;
      for (const dds::FrameRef& f : dds::frames_of(m))
        a.cameras.push_back(f.camera_id);
      if (const sim::SheetMesh* truth = world_for(m.data_time_ns))
        a.surface_rms_mm =
            evaluation::model_error(dds::to_paper_state(m), *truth, layout_).surface_rms_mm;
      std::lock_guard lock(mutex_);
      arrivals_.push_back(std::move(a));
    });
    thread_ = std::thread([this] { loop_.run(); });
  }
  ~Paper3DWatch() {
    loop_.stop();
    thread_.join();
  }
  Paper3DWatch(const Paper3DWatch&) = delete;
  Paper3DWatch& operator=(const Paper3DWatch&) = delete;

  std::vector<Paper3DArrival> arrivals() const {
    std::lock_guard lock(mutex_);
    return arrivals_;
  }
  /// The arrivals at or after from_ns (a poll's copy stays short on a long run).
  std::vector<Paper3DArrival> arrivals_since(std::int64_t from_ns) const {
    std::lock_guard lock(mutex_);
    const auto first =
        std::partition_point(arrivals_.begin(), arrivals_.end(),
                             [&](const Paper3DArrival& a) { return a.arrival_ns < from_ns; });
    return {first, arrivals_.end()};
  }
  std::size_t count() const {
    std::lock_guard lock(mutex_);
    return arrivals_.size();
  }
  /// The newest arrival's incarnation (0: none yet).
  std::uint64_t owner() const {
    std::lock_guard lock(mutex_);
    return arrivals_.empty() ? 0 : arrivals_.back().incarnation;
  }

  /// Waits up to `timeout` until `n` samples in a row came from one incarnation other than
  /// `not_this` (0: any), with gaps below 0.5 s; that incarnation, or 0.
  std::uint64_t wait_for_steady_owner(std::uint64_t not_this, int n,
                                      std::chrono::milliseconds timeout) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      {
        std::lock_guard lock(mutex_);
        const int size = static_cast<int>(arrivals_.size());
        if (size >= n) {
          const std::uint64_t id = arrivals_.back().incarnation;
          bool steady = id != not_this;
          for (int k = size - n; k < size && steady; ++k)
            steady = arrivals_[k].incarnation == id &&
                     (k == size - n ||
                      arrivals_[k].arrival_ns - arrivals_[k - 1].arrival_ns < 500'000'000);
          if (steady) return id;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return 0;
  }

  /// The fault at `fault_ns` (dds::now_ns()) as seen until `until_ns`: the longest gap between
  /// the arrivals from the last one before the fault to `until_ns` (up to `until_ns` itself when
  /// nothing came after the last), and the first `first_samples` of the incarnation that took
  /// over.
  Failover failover(std::int64_t fault_ns, std::int64_t until_ns, int first_samples = 5) const {
    const std::vector<Paper3DArrival> all = arrivals();
    Failover f;
    std::size_t start = 0;
    for (std::size_t k = 0; k < all.size(); ++k)
      if (all[k].arrival_ns <= fault_ns) start = k;
    if (all.empty()) return f;
    f.from = all[start].incarnation;
    for (std::size_t k = 0; k <= start; ++k)
      if (all[k].incarnation == f.from && all[k].arrival_ns > fault_ns - 2'000'000'000 &&
          !std::isnan(all[k].surface_rms_mm))
        f.before_rms_mm.push_back(all[k].surface_rms_mm);
    std::int64_t previous = all[start].arrival_ns;
    std::int64_t longest = 0;
    for (std::size_t k = start + 1; k < all.size() && all[k].arrival_ns <= until_ns; ++k) {
      longest = std::max(longest, all[k].arrival_ns - previous);
      if (all[k].incarnation != f.from && f.to == 0) {
        f.to = all[k].incarnation;
        f.to_host = all[k].host;
        f.to_after_fault_ms = static_cast<double>(all[k].arrival_ns - fault_ns) * 1e-6;
        f.switch_gap_ms = static_cast<double>(all[k].arrival_ns - previous) * 1e-6;
      }
      previous = all[k].arrival_ns;
      if (f.to != 0 && all[k].incarnation == f.to && !std::isnan(all[k].surface_rms_mm) &&
          static_cast<int>(f.first_rms_mm.size()) < first_samples)
        f.first_rms_mm.push_back(all[k].surface_rms_mm);
    }
    longest = std::max(longest, until_ns - previous);
    f.silence_ms = static_cast<double>(longest) * 1e-6;
    return f;
  }

 private:
  // The newest world no later than the data (the captures render the newest world they have).
  const sim::SheetMesh* world_for(std::int64_t data_time_ns) const {
    const sim::SheetMesh* best = nullptr;
    for (const auto& [t, sheet] : worlds_)
      if (t <= data_time_ns || best == nullptr) best = &sheet;
    return best;
  }

  markers::SheetLayout layout_;
  dds::Topic<dds::Paper3DMsg> paper3d_topic_;
  dds::Topic<dds::WorldStateMsg> world_topic_;
  dds::Reader<dds::Paper3DMsg> paper3d_;
  dds::Reader<dds::WorldStateMsg> world_;
  dds::WaitsetLoop loop_;
  std::deque<std::pair<std::int64_t, sim::SheetMesh>> worlds_;  // the loop's thread only
  mutable std::mutex mutex_;
  std::vector<Paper3DArrival> arrivals_;
  std::thread thread_;
};

}  // namespace papertrack::testing
