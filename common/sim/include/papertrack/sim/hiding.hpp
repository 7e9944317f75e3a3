#pragma once
// Hands placed to hide a chosen share of the markers from a rig (the occlusion levels of the
// model evaluation: 0, 25, 50, 75 % of the markers hidden by occluders, not by deleting
// data).
//
// "Hidden" means what matters to a reconstruction: no camera sees the marker fully any more
// (ground_truth.hpp). The share is of the markers that some camera sees fully without the new
// hands, so markers the sheet hides from itself or that lie out of view are not counted as hidden
// by hands. The hands rest on the sheet (HandOnSheet), so they move with it through a timed
// scenario and the hidden share stays near the target; it is planned over several times of the
// scenario and reported, not guaranteed: 75 % of an A4 sheet needs about three hands pressed
// flat on it.

#include <cstdint>
#include <vector>

#include "papertrack/geometry/camera.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/ground_truth.hpp"
#include "papertrack/sim/hands.hpp"
#include "papertrack/sim/scenario.hpp"

namespace papertrack::sim {

struct HidingOptions {
  int max_hands = 3;
  int candidates = 120;  // random hand placements tried
  int beam_width = 40;   // combinations kept per number of hands
  /// Times at which the hidden share is measured; empty: t = 0 for a static scenario, five times
  /// evenly over the duration (ends included) for a timed one.
  std::vector<double> times_s;
  GroundTruthOptions truth;
};

struct HidingPlan {
  std::vector<HandOnSheet> hands;  // add with with_hands_on_sheet
  int markers = 0;                 // in the layout
  /// Per sample time: markers some camera sees fully without the new hands, the target
  /// round(fraction * seen), and the markers the hands hide.
  std::vector<double> times_s;
  std::vector<int> seen_without;
  std::vector<int> target_hidden;
  std::vector<int> hidden;
  /// Mean over the times of hidden / seen_without.
  double hidden_fraction = 0.0;
};

/// Chooses up to max_hands hands resting on the sheet (random placements over the sheet with the
/// arm leaving over the nearest edge, no two overlapping, none overlapping the scenario's own
/// hands) whose hidden counts are closest to the targets, summed over the times; fewer hands win
/// a tie. Deterministic for a seed. Throws std::invalid_argument if fraction is not in [0, 1] or
/// the options are not positive.
HidingPlan plan_hands_to_hide(const Scenario& scenario, const markers::SheetLayout& layout,
                              const std::vector<geometry::PinholeCamera>& cameras, double fraction,
                              std::uint32_t seed, const HidingOptions& options = {});

/// The same for one world state (a static scene; options.times_s is ignored, the plan has the
/// single time state.time_s).
HidingPlan plan_hands_to_hide(const WorldState& state, const markers::SheetLayout& layout,
                              const std::vector<geometry::PinholeCamera>& cameras, double fraction,
                              std::uint32_t seed, const HidingOptions& options = {});

}  // namespace papertrack::sim
