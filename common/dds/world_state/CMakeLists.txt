# WorldState <-> sim::WorldState (the simulator's world).
papertrack_library(dds_world_state
  SOURCES src/convert_world_state.cpp
  DEPS papertrack::dds_values papertrack::dds_robot papertrack::sim)
