#pragma once
// Random still sheets the models were never tuned on (docs/sim.md, "Random scenes"): a seeded
// generator of exactly isometric bends about generator lines in any paper direction (troughs,
// arches, a curl at one end or both, S-bends, folds along a random line, a folded-up corner, or
// flat), with either face up and a random pose on the table. Each scene carries its exact truth
// (the closed-form surface, sheet_shapes.hpp). The hands that hide markers are added by the
// caller (plan_hands_to_hide), so that one bent sheet can be measured with and without them.

#include <cstdint>
#include <string>
#include <string_view>

#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::sim {

enum class RandomBend { kFlat, kTrough, kArch, kCurl, kDoubleCurl, kSBend, kFold, kCornerFold };
std::string_view to_string(RandomBend bend);

struct RandomSceneOptions {
  double paper_width_mm = 210.0;
  double paper_height_mm = 297.0;
  double node_spacing_mm = 4.0;  // of the true mesh (keeps it within 0.1 mm of the closed form)
  /// Radii of the troughs, arches, curls and S-bends; the radius is raised where the bend would
  /// otherwise turn the sheet by more than ~150 degrees (a roll that hides itself).
  double min_radius_mm = 80.0;
  double max_radius_mm = 300.0;
  /// Folds: a tight bend (radius 10-25 mm) by 20-60 degrees (a corner: 30-70).
  geometry::Workspace workspace = {-0.5, 0.5, -0.35, 0.35};
};

struct RandomScene {
  std::uint32_t seed = 0;
  RandomBend bend = RandomBend::kFlat;
  markers::Face face_up = markers::Face::kFront;
  double radius_mm = 0.0;       // of the bend (0 when flat)
  double across_angle_rad = 0;  // paper direction across the generators
  SheetMesh sheet;              // resting on the table (lowest node at the rest height)
  /// One line: the bend, its radius and direction, the face up.
  std::string description() const;
};

/// The scene of `seed`: the same on every platform. Throws std::invalid_argument for bad options
/// (non-positive sizes or spacing, min radius > max radius, an empty workspace).
RandomScene random_scene(std::uint32_t seed, const RandomSceneOptions& options = {});

}  // namespace papertrack::sim
