#pragma once
// DDS in tests: every test runs on the built-in loopback configuration (nothing leaves the
// machine) in a domain of its own, so that ctest's parallel processes never see each other's
// samples. Domain ids of the tests (docs/dds.md, "Domain ids"):
//   100-129 tests/unit/test_dds_layer.cpp, 130-139 tests/unit/test_dds_convert.cpp,
//   150-199 tests/integration (monitor, processes).

#include <memory>
#include <string>

#include "papertrack/dds/domain.hpp"

namespace papertrack::testing {

inline std::shared_ptr<dds::Domain> loopback_domain(int domain_id) {
  return std::make_shared<dds::Domain>(dds::DomainConfig::loopback(domain_id));
}

}  // namespace papertrack::testing
