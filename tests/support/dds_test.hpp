#pragma once
// DDS in tests: every test runs on the built-in loopback configuration (nothing leaves the
// machine) in a domain of its own, so that ctest's parallel processes never see each other's
// samples. Domain ids of the tests (docs/dds.md, "Domain ids"):
//   100-129 tests/unit/test_dds_layer.cpp, 130-139 tests/unit/test_dds_convert.cpp,
//   150-199 tests/integration (monitor, processes), 200-209 tests/integration/test_task.cpp.

#include <chrono>
#include <memory>
#include <string>

#include "papertrack/dds/domain.hpp"
#include "papertrack/dds/topic.hpp"

namespace papertrack::testing {

inline std::shared_ptr<dds::Domain> loopback_domain(int domain_id) {
  return std::make_shared<dds::Domain>(dds::DomainConfig::loopback(domain_id));
}

/// The two ends of one topic as two processes would hold them: a writer in one participant and a
/// reader in another, on a loopback domain of their own. Call matched() before writing.
template <class T>
struct TopicLink {
  explicit TopicLink(int domain_id)
      : domain(loopback_domain(domain_id)),
        writer_side(domain, "writer"),
        reader_side(domain, "reader"),
        writer_topic(writer_side),
        reader_topic(reader_side),
        writer(writer_side, writer_topic),
        reader(reader_side, reader_topic) {}
  /// True once the writer sees the reader.
  bool matched(std::chrono::milliseconds timeout = std::chrono::seconds(5)) const {
    return writer.wait_for_readers(1, timeout);
  }

  std::shared_ptr<dds::Domain> domain;
  dds::Participant writer_side, reader_side;
  dds::Topic<T> writer_topic, reader_topic;
  dds::Writer<T> writer;
  dds::Reader<T> reader;
};

}  // namespace papertrack::testing
