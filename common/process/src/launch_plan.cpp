#include "papertrack/process/launch_plan.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "papertrack/text/one_line.hpp"

namespace papertrack::process {

LaunchError::LaunchError(const std::string& what) : std::runtime_error(text::one_line(what)) {}

namespace {

using nlohmann::json;

std::string substitute(std::string text, const std::filesystem::path& plan_dir) {
  const std::string key = "${plan_dir}";
  for (auto at = text.find(key); at != std::string::npos; at = text.find(key, at))
    text.replace(at, key.size(), plan_dir.string());
  return text;
}

std::string string_field(const json& object, const char* key, const std::string& where,
                         std::optional<std::string> fallback = std::nullopt) {
  const auto it = object.find(key);
  if (it == object.end()) {
    if (fallback) return *fallback;
    throw LaunchError(where + ": \"" + key + "\" missing");
  }
  if (!it->is_string() || it->get<std::string>().empty())
    throw LaunchError(where + ": \"" + key + "\" must be a non-empty string");
  return it->get<std::string>();
}

RestartPolicy restart_from_name(const std::string& name, const std::string& where) {
  if (name == "never") return RestartPolicy::kNever;
  if (name == "on-failure") return RestartPolicy::kOnFailure;
  if (name == "always") return RestartPolicy::kAlways;
  throw LaunchError(where + ": \"restart\" must be never, on-failure or always, got '" + name +
                    "'");
}

}  // namespace

std::string_view to_string(RestartPolicy policy) {
  switch (policy) {
    case RestartPolicy::kNever:
      return "never";
    case RestartPolicy::kOnFailure:
      return "on-failure";
    case RestartPolicy::kAlways:
      return "always";
  }
  return "unknown";
}

std::vector<ServiceSpec> LaunchPlan::for_host(std::string_view host) const {
  std::vector<ServiceSpec> out;
  for (const auto& s : services)
    if (s.host == host) out.push_back(s);
  return out;
}

LaunchPlan launch_plan_from_json(std::string_view text, const std::filesystem::path& plan_dir) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number overflow
    throw LaunchError(std::string("not valid JSON: ") + e.what());
  }
  if (!root.is_object()) throw LaunchError("expected a JSON object");
  LaunchPlan plan;
  plan.name = string_field(root, "name", "plan", "unnamed");
  if (const auto env = root.find("env"); env != root.end()) {
    if (!env->is_object()) throw LaunchError("\"env\" must be an object of strings");
    for (const auto& [key, value] : env->items()) {
      if (!value.is_string()) throw LaunchError("env " + key + ": must be a string");
      plan.env[key] = substitute(value.get<std::string>(), plan_dir);
    }
  }
  const auto services = root.find("services");
  if (services == root.end() || !services->is_array() || services->empty())
    throw LaunchError("\"services\" must be a non-empty array");
  std::set<std::string> names;
  for (std::size_t i = 0; i < services->size(); ++i) {
    const json& s = (*services)[i];
    const std::string where = "services[" + std::to_string(i) + "]";
    if (!s.is_object()) throw LaunchError(where + ": expected an object");
    ServiceSpec spec;
    spec.name = string_field(s, "name", where);
    if (!names.insert(spec.name).second)
      throw LaunchError(where + ": duplicate service name '" + spec.name + "'");
    spec.host = string_field(s, "host", where, "local");
    spec.program = string_field(s, "program", where);
    if (const auto args = s.find("args"); args != s.end()) {
      if (!args->is_array()) throw LaunchError(where + ": \"args\" must be an array of strings");
      for (const auto& a : *args) {
        if (!a.is_string()) throw LaunchError(where + ": \"args\" must be an array of strings");
        spec.args.push_back(substitute(a.get<std::string>(), plan_dir));
      }
    }
    spec.restart = restart_from_name(string_field(s, "restart", where, "on-failure"), where);
    plan.services.push_back(std::move(spec));
  }
  return plan;
}

LaunchPlan read_launch_plan(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw LaunchError(file.string() + ": cannot read");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return launch_plan_from_json(text.str(), std::filesystem::absolute(file).parent_path());
  } catch (const LaunchError& e) {
    throw LaunchError(file.string() + ": " + e.what());
  }
}

}  // namespace papertrack::process
