#pragma once
// The world's scenarios: what the sheet does, and the hands over it, as a function of time
// (docs/sim.md, "Scenarios"). Every shape is a closed-form developable surface (sheet_shapes.hpp),
// so paper distances are kept exactly and the node grid's edges to well within 0.5 %; the sheet
// never goes below the table (z >= 0). A scenario is a pure function of (name, seed, options, t):
// the same arguments give the same world on every platform.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/sim/hands.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::sim {

class Scenario {
 public:
  virtual ~Scenario() = default;
  /// The registry name (scenario_names()).
  virtual std::string name() const = 0;
  /// Length of the motion in seconds; 0 for a static scene, whose state is the same at every t.
  virtual double duration_s() const = 0;
  /// The world at time t (clamped to [0, duration]; WorldState::time_s is t as given).
  virtual WorldState at(double t_s) const = 0;
};

struct ScenarioOptions {
  double paper_width_mm = 210.0;
  double paper_height_mm = 297.0;
  /// Largest node spacing of the mesh; 0 takes the scenario's default (4 mm, the crease 1.5 mm),
  /// which keeps the bilinear surface within 0.1 mm of the closed-form one.
  double node_spacing_mm = 0.0;
  /// Add the scenario's hands: the grip at a lifted edge, hands holding bent edges, a hand pushing
  /// the sliding sheet, a hand resting on a flat one. Without them the sheet moves by itself.
  bool with_hands = false;
  /// Where random placements go; a sheet at rest lies wholly inside it.
  geometry::Workspace workspace = {-0.5, 0.5, -0.35, 0.35};
};

/// The scenarios, static ones first: flat, flipped, cylinder, corner_curl, s_bend, crease,
/// hanging; then the timed ones: bend_grow, pickup, slide.
std::vector<std::string> scenario_names();
/// One line on what the scenario shows; throws std::invalid_argument for an unknown name.
std::string scenario_description(std::string_view name);

/// Throws std::invalid_argument naming the known scenarios for an unknown name, and for bad
/// options (non-positive paper size, negative spacing, an empty workspace).
std::unique_ptr<Scenario> make_scenario(std::string_view name, std::uint32_t seed,
                                        const ScenarioOptions& options = {});

/// A scenario with extra hands resting on its sheet (hand_on_sheet at every t), added after the
/// scenario's own. Same name and duration.
std::unique_ptr<Scenario> with_hands_on_sheet(std::unique_ptr<Scenario> scenario,
                                              std::vector<HandOnSheet> hands);

}  // namespace papertrack::sim
