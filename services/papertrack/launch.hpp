#pragma once
// `papertrack launch FILE`: starts the services of a launch plan for this host, watches and
// restarts them, and stops them all on SIGINT/SIGTERM or after --duration
// (docs/services/papertrack.md).

#include "papertrack/cli/args.hpp"

namespace papertrack::launcher {

/// The flags launch() takes, for the command line's parser.
inline const std::set<std::string, std::less<>> kLaunchFlags = {"--host", "--duration",
                                                                "--log-dir"};
int launch(const cli::Args& args);

}  // namespace papertrack::launcher
