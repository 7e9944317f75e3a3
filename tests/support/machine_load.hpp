#pragma once
// The machine's load average over the last minute, as the measuring harnesses print it beside
// their figures (they depend on it: 2 shared cores).

#include <fstream>
#include <string>

namespace papertrack::testing {

inline std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one;
  in >> one;
  return one;
}

}  // namespace papertrack::testing
