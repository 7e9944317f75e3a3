#pragma once
// papertrack-sim run: the world in real time on DDS (docs/services/sim.md, "run"). Steps a
// scenario at wall-clock time and publishes the WorldState topic (sheet mesh and occluders),
// which synthetic captures film and the demo takes its ground truth from.

#include "papertrack/cli/args.hpp"

namespace papertrack::sim_tool {

inline constexpr const char* kLiveUsage =
    "       papertrack-sim run --scenario NAME [--seed S] [--rate HZ] [--duration S]\n"
    "                          [--loop] [--hands] [--hide FRACTION] [--rig DIR] [--layout FILE]\n"
    "                          [--domain N] [--config FILE] [--partition P] [--status-period S]\n";
inline constexpr const char* kLiveHelp =
    "run     steps the scenario in real time (t = seconds since start; a timed scenario stays\n"
    "        at its end) and publishes WorldState on DDS until Ctrl-C, SIGTERM or --duration\n"
    "  --rate HZ        world states per second (default 30)\n"
    "  --loop           a timed scenario runs forwards, backwards, and again, instead of\n"
    "                   staying at its end\n"
    "  --duration S     stop after S seconds (default: run until stopped)\n"
    "  --domain N       DDS domain id, 0..232 (default 0)\n"
    "  --config FILE    Cyclone DDS configuration (default $CYCLONEDDS_URI, else the built-in\n"
    "                   loopback configuration: nothing leaves the machine)\n"
    "  --partition P    publish in DDS partition P\n"
    "  --status-period S  a status line every S seconds (default 5; 0: none)\n";

/// Runs `papertrack-sim run`. Returns the exit code; throws cli::UsageError for bad flags and
/// std::runtime_error for a bad rig, layout or DDS configuration.
int run_live(const cli::Args& args);

}  // namespace papertrack::sim_tool
