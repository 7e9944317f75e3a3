#pragma once
// `papertrack demo`: the whole system on the synthetic world, on loopback DDS
// (docs/services/papertrack.md, "demo"). Its parts: demo_options (the flags, parsed once),
// demo_plan (the services started), demo_observers (the topics followed), demo_report (status
// line, summary, result), demo_pictures.

#include "papertrack/cli/args.hpp"

namespace papertrack::demo {

int run_demo(const cli::Args& args);

}  // namespace papertrack::demo
