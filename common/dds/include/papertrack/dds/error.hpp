#pragma once
// Errors of the DDS layer: a Cyclone DDS call that failed, with what we were doing.

#include <dds/dds.h>

#include <stdexcept>
#include <string>
#include <string_view>

namespace papertrack::dds {

/// A Cyclone DDS call failed: "what: Cyclone's reason".
struct DdsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Throws DdsError("what: <reason>") when `result` is a negative return code (or entity).
inline dds_return_t check(dds_return_t result, std::string_view what) {
  if (result < 0) throw DdsError(std::string(what) + ": " + dds_strretcode(result));
  return result;
}

}  // namespace papertrack::dds
