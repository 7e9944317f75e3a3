#pragma once
// The flags papertrack-sim's commands share (render, mosaic, run): each command takes its own
// flags only, a scenario must be one the registry knows, and a path flag must not be empty. One
// place, so that every command answers the same mistake with the same message.

#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>

#include "papertrack/cli/args.hpp"

namespace papertrack::sim_tool {

/// A UsageError "FLAG is not an option of COMMAND" for the first of `flags` that is given.
void reject_flags(const cli::Args& args, const std::string& command,
                  std::initializer_list<const char*> flags);
/// "a, b, c": the scenario names, for messages.
std::string known_scenarios();
/// --scenario: required, and one of sim::scenario_names() (a UsageError naming them otherwise).
std::string scenario_flag(const cli::Args& args);
/// A path flag when given; a UsageError "FLAG needs WHAT" when given empty.
std::optional<std::filesystem::path> path_flag(const cli::Args& args, const std::string& flag,
                                               const std::string& what);

}  // namespace papertrack::sim_tool
