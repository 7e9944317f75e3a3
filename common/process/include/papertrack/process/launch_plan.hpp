#pragma once
// A launch description (docs/services/papertrack.md, "launch"): which services run on which
// host, with which arguments and environment. JSON:
//
//   {"name": "demo",
//    "env": {"CYCLONEDDS_URI": "file://${plan_dir}/../dds/loopback.xml"},
//    "services": [
//      {"name": "capture-cam0", "host": "local", "program": "papertrack-capture",
//       "args": ["--camera", "cam0"], "restart": "on-failure"}, ...]}
//
// "${plan_dir}" in env values and args is the folder of the file; "host" defaults to "local",
// "restart" to "on-failure" (also "always" and "never").

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace papertrack::process {

/// A launch file that cannot be used: "FILE: reason".
struct LaunchError : std::runtime_error {
  /// The message with control characters from the input escaped (text::one_line): one line.
  explicit LaunchError(const std::string& what);
};

enum class RestartPolicy { kNever, kOnFailure, kAlways };
std::string_view to_string(RestartPolicy policy);

struct ServiceSpec {
  std::string name;  // unique in the plan
  std::string host = "local";
  std::string program;
  std::vector<std::string> args;
  RestartPolicy restart = RestartPolicy::kOnFailure;
};

struct LaunchPlan {
  std::string name;
  std::map<std::string, std::string> env;
  std::vector<ServiceSpec> services;  // in start order

  /// The services of one host, in start order.
  std::vector<ServiceSpec> for_host(std::string_view host) const;
};

/// Parses a plan; `plan_dir` replaces "${plan_dir}". Throws LaunchError (without the file name).
LaunchPlan launch_plan_from_json(std::string_view text, const std::filesystem::path& plan_dir);
/// Reads a plan file. Throws LaunchError "FILE: reason".
LaunchPlan read_launch_plan(const std::filesystem::path& file);

}  // namespace papertrack::process
