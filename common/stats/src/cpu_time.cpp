#include "papertrack/stats/cpu_time.hpp"

#include <ctime>

namespace papertrack::stats {

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace papertrack::stats
