#pragma once
// Which services `papertrack demo` starts, with which arguments (the plan the supervisor runs).

#include <vector>

#include "demo_options.hpp"
#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/process/launch_plan.hpp"

namespace papertrack::demo {

/// The pick-up's robot (RobotCommand/RobotState key), given to the world and the controller.
inline constexpr const char* kPickupRobotId = "sim";

/// Tracking: papertrack-sim run on the scenario, one papertrack-capture per camera of the rig,
/// papertrack-modeller. The pick-up: papertrack-sim run --robot (the world of robot and sheet),
/// the same captures and modeller, and papertrack-task --exit-when-done (not restarted: its exit
/// is the task's end). Every service gets the demo's DDS flags.
std::vector<process::ServiceSpec> demo_services(const DemoOptions& options,
                                                const geometry::CameraRig& rig);

}  // namespace papertrack::demo
