// A launch plan's JSON (docs/services/papertrack.md, `papertrack launch`): a plan, or LaunchError
// with one line.
#include <set>

#include "fuzz_support.hpp"
#include "papertrack/process/launch_plan.hpp"

using namespace papertrack;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const process::LaunchPlan plan =
        process::launch_plan_from_json(fuzz::text_of(data, size), "plans");
    std::set<std::string> names;
    for (const process::ServiceSpec& s : plan.services) {
      if (!names.insert(s.name).second) fuzz::broken("two services of one name accepted");
      if (s.program.empty()) fuzz::broken("a service without a program accepted");
    }
  } catch (const process::LaunchError& e) {
    fuzz::expect_one_line(e.what());
  }
  return 0;
}
