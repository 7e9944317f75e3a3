#pragma once
// Typed topics, writers and readers over Cyclone's C API (docs/dds.md).
//
//   Topic<papertrack_msg_Paper2D> topic(participant);           // name and type from TopicTraits
//   Writer<papertrack_msg_Paper2D> writer(publisher, topic);    // QoS from TopicTraits::qos()
//   writer.write(*sample, capture_time_ns);                     // source timestamp = capture
//   reader.take([](const papertrack_msg_Paper2D& s, const SampleInfo& info) { ... });

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "papertrack/dds/domain.hpp"
#include "papertrack/dds/error.hpp"
#include "papertrack/dds/qos.hpp"
#include "papertrack/dds/sample.hpp"

namespace papertrack::dds {

template <class T>
class Topic {
 public:
  /// The topic of T under its standard name, or another name (tests, side-by-side systems).
  explicit Topic(const Participant& participant,
                 const std::string& name = TopicTraits<T>::kTopicName)
      : name_(name),
        entity_(participant,
                check(dds_create_topic(participant.handle(), &TopicTraits<T>::descriptor(),
                                       name.c_str(), nullptr, nullptr),
                      "creating topic " + name)) {}
  dds_entity_t handle() const { return entity_.handle(); }
  const std::string& name() const { return name_; }
  const Entity& entity() const { return entity_; }

 private:
  std::string name_;
  Entity entity_;
};

/// What a reader knows of a sample besides its data.
struct SampleInfo {
  std::int64_t source_time_ns = 0;  // the writer's timestamp (dds_write_ts: the capture time)
  std::int64_t arrival_ns = 0;      // when this process took it (now_ns())
  dds_instance_handle_t instance = 0;
  dds_instance_handle_t publication = 0;  // the writer (DCPSPublication's instance handle)
};

/// Publication or subscription matching: how many peers, now.
inline std::uint32_t matched_count(dds_entity_t entity, bool writer) {
  if (writer) {
    dds_publication_matched_status_t status;
    check(dds_get_publication_matched_status(entity, &status), "publication matched status");
    return status.current_count;
  }
  dds_subscription_matched_status_t status;
  check(dds_get_subscription_matched_status(entity, &status), "subscription matched status");
  return status.current_count;
}

/// Polls until `entity` matches at least `count` peers; false on timeout.
inline bool wait_for_matches(dds_entity_t entity, bool writer, std::uint32_t count,
                             std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (matched_count(entity, writer) < count) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

template <class T>
class Writer {
 public:
  Writer(const Publisher& publisher, const Topic<T>& topic, const Qos& qos = TopicTraits<T>::qos())
      : topic_(topic.entity()),
        entity_(publisher.participant(),
                check(dds_create_writer(publisher.handle(), topic.handle(), qos.get(), nullptr),
                      "creating a writer of " + topic.name())) {}
  /// A writer in the default partition.
  Writer(const Participant& participant, const Topic<T>& topic,
         const Qos& qos = TopicTraits<T>::qos())
      : topic_(topic.entity()),
        entity_(participant,
                check(dds_create_writer(participant.handle(), topic.handle(), qos.get(), nullptr),
                      "creating a writer of " + topic.name())) {}

  /// Publishes with the current time as source timestamp.
  void write(const T& sample) { check(dds_write(handle(), &sample), "write"); }
  /// Publishes with this source timestamp (e.g. the frame's capture time).
  void write(const T& sample, std::int64_t source_time_ns) {
    check(dds_write_ts(handle(), &sample, source_time_ns), "write");
  }
  /// The instance of this key is gone (readers see it disposed; memory topics forget it).
  void dispose(const T& key_sample) { check(dds_dispose(handle(), &key_sample), "dispose"); }

  std::uint32_t matched_readers() const { return matched_count(handle(), true); }
  bool wait_for_readers(std::uint32_t count, std::chrono::milliseconds timeout) const {
    return wait_for_matches(handle(), true, count, timeout);
  }
  dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity topic_;  // kept alive while the writer lives (declared first: deleted last)
  Entity entity_;
};

template <class T>
class Reader {
 public:
  Reader(const Subscriber& subscriber, const Topic<T>& topic,
         const Qos& qos = TopicTraits<T>::qos())
      : topic_(topic.entity()),
        entity_(subscriber.participant(),
                check(dds_create_reader(subscriber.handle(), topic.handle(), qos.get(), nullptr),
                      "creating a reader of " + topic.name())) {}
  /// A reader in the default partition.
  Reader(const Participant& participant, const Topic<T>& topic,
         const Qos& qos = TopicTraits<T>::qos())
      : topic_(topic.entity()),
        entity_(participant,
                check(dds_create_reader(participant.handle(), topic.handle(), qos.get(), nullptr),
                      "creating a reader of " + topic.name())) {}

  /// Takes up to `max_samples` (loaned, returned before this returns, also when `handler`
  /// throws) and calls handler(const T&, const SampleInfo&) for each one with data. The
  /// references are valid during the call only. Returns how many samples had data.
  template <class F>
  std::size_t take(F&& handler, std::uint32_t max_samples = 32) {
    std::uint32_t raw = 0;
    return take_batch(handler, max_samples < kBatch ? max_samples : kBatch, raw);
  }

  /// take() until the reader is empty.
  template <class F>
  std::size_t take_all(F&& handler) {
    std::size_t total = 0;
    for (;;) {
      std::uint32_t raw = 0;
      total += take_batch(handler, kBatch, raw);
      if (raw < kBatch) return total;
    }
  }

  struct Received {
    Owned<T> sample;
    SampleInfo info;
  };
  /// Takes up to `max_samples` as copies the caller owns.
  std::vector<Received> take_copies(std::uint32_t max_samples = 32) {
    std::vector<Received> out(max_samples);
    std::vector<void*> buffers(max_samples);
    std::vector<dds_sample_info_t> infos(max_samples);
    for (std::uint32_t i = 0; i < max_samples; ++i)
      buffers[i] = out[i].sample.get();
    const dds_return_t taken =
        check(dds_take(handle(), buffers.data(), infos.data(), max_samples, max_samples), "take");
    const std::int64_t arrival = now_ns();
    std::vector<Received> result;
    for (dds_return_t i = 0; i < taken; ++i) {
      if (!infos[i].valid_data) continue;
      out[i].info = info_of(infos[i], arrival);
      result.push_back(std::move(out[i]));
    }
    return result;
  }

  /// Takes up to `max_samples` (at most 64) without deserializing them and calls
  /// handler(std::size_t serialized_bytes, const SampleInfo&) for each one with data: the size
  /// on the wire (CDR, with its 4-byte header), for who measures bandwidth or sizes rather than
  /// contents. Returns how many samples were taken, with data or not (0: the reader is empty).
  template <class F>
  std::uint32_t take_serialized(F&& handler, std::uint32_t max_samples = 64) {
    constexpr std::uint32_t kMax = 64;
    const std::uint32_t n = max_samples < kMax ? max_samples : kMax;
    struct Refs {
      ddsi_serdata* data[kMax];
      dds_return_t count = 0;
      ~Refs() {
        for (dds_return_t i = 0; i < count; ++i)
          ddsi_serdata_unref(data[i]);
      }
    } refs;
    dds_sample_info_t infos[kMax];
    refs.count = check(dds_takecdr(handle(), refs.data, n, infos, DDS_ANY_STATE), "take");
    const std::int64_t arrival = now_ns();
    for (dds_return_t i = 0; i < refs.count; ++i)
      if (infos[i].valid_data)
        handler(static_cast<std::size_t>(ddsi_serdata_size(refs.data[i])),
                info_of(infos[i], arrival));
    return static_cast<std::uint32_t>(refs.count);
  }

  /// Waits up to `timeout` for a sample and takes the first one; nothing on timeout.
  std::optional<Received> take_one(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      auto got = take_copies(1);
      if (!got.empty()) return std::move(got.front());
      if (std::chrono::steady_clock::now() >= end) return std::nullopt;
      wait_for_data(std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now()));
    }
  }

  /// Blocks until the reader holds a sample (or `timeout`); true when it does.
  bool wait_for_data(std::chrono::milliseconds timeout) {
    const dds_entity_t ws = check(dds_create_waitset(dds_get_participant(handle())), "waitset");
    const dds_entity_t cond = dds_create_readcondition(handle(), DDS_ANY_STATE);
    dds_waitset_attach(ws, cond, 0);
    const dds_return_t n = dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(timeout.count()));
    dds_delete(cond);
    dds_delete(ws);
    return n > 0;
  }

  std::uint32_t matched_writers() const { return matched_count(handle(), false); }
  bool wait_for_writers(std::uint32_t count, std::chrono::milliseconds timeout) const {
    return wait_for_matches(handle(), false, count, timeout);
  }
  dds_entity_t handle() const { return entity_.handle(); }
  const Participant& participant() const { return entity_.participant(); }

 private:
  static constexpr std::uint32_t kBatch = 32;

  template <class F>
  std::size_t take_batch(F& handler, std::uint32_t n, std::uint32_t& raw) {
    void* buffers[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    const dds_return_t taken = check(dds_take(handle(), buffers, infos, n, n), "take");
    raw = static_cast<std::uint32_t>(taken);
    struct Loan {
      dds_entity_t reader;
      void** buffers;
      dds_return_t count;
      ~Loan() {
        if (count > 0) dds_return_loan(reader, buffers, count);
      }
    } loan{handle(), buffers, taken};
    const std::int64_t arrival = now_ns();
    std::size_t delivered = 0;
    for (dds_return_t i = 0; i < taken; ++i) {
      if (!infos[i].valid_data) continue;
      handler(*static_cast<const T*>(buffers[i]), info_of(infos[i], arrival));
      ++delivered;
    }
    return delivered;
  }

  static SampleInfo info_of(const dds_sample_info_t& info, std::int64_t arrival) {
    return {info.source_timestamp, arrival, info.instance_handle, info.publication_handle};
  }
  Entity topic_;  // kept alive while the reader lives (declared first: deleted last)
  Entity entity_;
};

}  // namespace papertrack::dds
