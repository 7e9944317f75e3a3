#pragma once
// The world just before and just after now, from the last two states a live feed gave. A live
// feed (the simulator's WorldState topic, a robot trial's world) only knows the present, yet a
// camera's exposure spans an interval: this gives plan_exposure the motion over it, by moving the
// sheet's nodes and the hands' capsules at the velocity the two newest states show.

#include <optional>

#include "papertrack/sim/world_state.hpp"

namespace papertrack::sim {

class RecentWorld {
 public:
  /// Keeps `state` as the newest; the previous newest becomes the one before (a state no later
  /// than the newest replaces it: a feed that did not advance).
  void push(const WorldState& state);

  /// The world at t_s: the newest state with every sheet node and capsule end moved linearly
  /// through the two newest states (extrapolated beyond them), its time_s = t_s. Before two
  /// states with comparable meshes and hands (same node and part counts), the newest state as
  /// it is. Nothing before the first push.
  std::optional<WorldState> at(double t_s) const;

  /// True once two states with comparable meshes and hands give a velocity.
  bool has_motion() const;
  const std::optional<WorldState>& newest() const { return newest_; }

 private:
  std::optional<WorldState> before_, newest_;
};

}  // namespace papertrack::sim
