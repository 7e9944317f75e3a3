#pragma once
// `papertrack demo`: the whole system on the synthetic world, on loopback DDS
// (docs/services/papertrack.md, "demo").

#include <set>
#include <string>

#include "papertrack/cli/args.hpp"

namespace papertrack::demo {

inline const std::set<std::string, std::less<>> kDemoFlags = {
    "--out",  "--duration", "--scenario", "--seed",      "--model",   "--rate",
    "--hide", "--domain",   "--config",   "--partition", "--max-age", "--preload"};
inline const std::set<std::string, std::less<>> kDemoSwitches = {"--hands", "--quiet"};

int run_demo(const cli::Args& args);

}  // namespace papertrack::demo
