#pragma once
// papertrack-sim run --robot: the simulated robot as a robot driver on DDS (docs/services/sim.md,
// "run --robot"). Steps a robot_sim::RobotWorld in real time, takes RobotCommand (checked;
// malformed samples dropped with a rate-limited warning), and publishes WorldState (sheet mesh,
// hands' capsules: the synthetic cameras film it) and RobotState (a memory node).

#include "papertrack/cli/args.hpp"

namespace papertrack::sim_tool {

inline constexpr const char* kRobotUsage =
    "       papertrack-sim run --robot [--seed S | --sheet-x M --sheet-y M --sheet-yaw-deg D\n"
    "                          --curl MM] [--robot-id ID] [--rate HZ] [--duration S] [--rig DIR]\n"
    "                          [--layout FILE] [--domain N] [--config FILE] [--partition P]\n"
    "                          [--status-period S]\n";
inline constexpr const char* kRobotHelp =
    "run --robot  the simulated robot instead of a scenario: a sheet on a table and two hands,\n"
    "        stepped in real time; takes RobotCommand, publishes WorldState and RobotState\n"
    "  --seed S         draw the sheet's start (position, yaw, a curl in 3 of 10) in the rig's\n"
    "                   workspace from S\n"
    "  --sheet-x M, --sheet-y M, --sheet-yaw-deg D  the sheet's centre and yaw (default 0 0 0)\n"
    "  --curl MM        the last MM of the sheet's long side rolled up at 40 mm radius\n"
    "  --robot-id ID    the robot's key on RobotCommand and RobotState (default sim)\n";

/// Runs `papertrack-sim run --robot`. Returns the exit code; throws cli::UsageError for bad flags
/// and std::runtime_error for a bad rig, layout or DDS configuration.
int run_robot(const cli::Args& args);

}  // namespace papertrack::sim_tool
