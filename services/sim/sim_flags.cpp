#include "sim_flags.hpp"

#include <algorithm>

#include "papertrack/sim/scenario.hpp"

namespace papertrack::sim_tool {

void reject_flags(const cli::Args& args, const std::string& command,
                  std::initializer_list<const char*> flags) {
  for (const char* flag : flags)
    if (args.has(flag))
      throw cli::UsageError(std::string(flag) + " is not an option of " + command);
}

std::string known_scenarios() {
  std::string names;
  for (const std::string& name : sim::scenario_names())
    names += (names.empty() ? "" : ", ") + name;
  return names;
}

std::string scenario_flag(const cli::Args& args) {
  const std::string name = args.required("--scenario");
  const auto names = sim::scenario_names();
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw cli::UsageError("unknown scenario '" + name + "' (" + known_scenarios() + ")");
  return name;
}

std::optional<std::filesystem::path> path_flag(const cli::Args& args, const std::string& flag,
                                               const std::string& what) {
  const auto value = args.value(flag);
  if (!value) return std::nullopt;
  if (value->empty()) throw cli::UsageError(flag + " needs " + what);
  return std::filesystem::path(*value);
}

}  // namespace papertrack::sim_tool
