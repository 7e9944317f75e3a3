#pragma once
// Library papertrack::dds_world_state: the WorldState topic and sim::WorldState.

#include <cstdint>
#include <span>

#include "papertrack/dds/sample.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/robot/robot_types.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::dds {

/// The world at `step`, with the robot's hands (as a robot driver reports them) as its summary.
Owned<WorldStateMsg> to_world_state(const sim::WorldState& world, std::uint64_t step,
                                    std::span<const robot::HandState> robot_hands = {});
sim::WorldState to_sim_world(const WorldStateMsg& message);

}  // namespace papertrack::dds
