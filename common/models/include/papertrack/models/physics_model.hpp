#pragma once
// The paper's physical model (section V-B): the sheet as a Bullet soft body, a patch of 4 x 4
// quads per marker (two triangles each) with stretch and bending links, resting on the table
// (z = 0) with friction. Seen markers pull the sheet with the velocity P-controller of eq. 2,
//   v = Kp (w - x),  Kp * dt = 0.9,
// applied before every one of the N = 10 simulation substeps of an update (set once per update
// it overshoots and diverges, docs/models.md); the rest of the sheet, hidden markers included,
// follows the physics. Bullet is private to the library: this header names none of its types.
//
// Units inside Bullet: centimetres (docs/models.md): the node spacing (~1.1 cm) is then of the
// order of one unit, far from Bullet's absolute epsilons, and its default voxel and margin sizes
// are overridden explicitly.

#include <memory>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"
#include "papertrack/models/single_view_depth.hpp"

namespace papertrack::models {

/// Which points of a seen marker the controller pulls to where the marker was observed.
enum class ControlPoints {
  /// The marker centre only (the paper): the centre's cell, its four nodes moved together.
  kMarkerCentres,
  /// Every node inside the marker's rectangle, to where the marker's pose puts it: the seen
  /// markers also impose their orientation (beyond the paper).
  kMarkerPatches,
};

struct PhysicsOptions {
  /// Single-view poses moved to the depth their multi-view neighbours give (single_view_depth.hpp).
  SingleViewDepthOptions single_view_depth = {};
  int quads_per_marker = 4;
  int substeps = 10;               // N of the paper
  double update_period_s = 0.025;  // simulated time per update (the paper's 40 Hz)
  double gain_dt = 0.9;            // Kp * dt, dt = update_period_s / substeps; in (0, 1]
  /// Patches by default: they fix each seen marker's tilt too, which halves the error where the
  /// sheet hangs or curls (hanging 2.1 against 4.2 mm RMS, docs/models.md).
  ControlPoints control = ControlPoints::kMarkerPatches;
  double mass_kg = 0.005;  // A4, 80 g/m^2
  /// Along world -z. Off by default: Bullet's position-based bending links are far softer than
  /// paper, so that at 9.81 the free border strips and the gaps between markers sag by 2-6 mm
  /// (docs/models.md has the measured table); without gravity hidden parts keep their shape.
  double gravity_m_s2 = 0.0;
  double margin_m = 0.0005;        // soft body collision margin; the table surface sits at z = 0
  int position_iterations = 2;     // Bullet piterations (link solver sweeps per substep)
  double stretch_stiffness = 1.0;  // kLST of the grid's edges and diagonals, [0, 1]
  /// Bending links between nodes this many cells apart along rows, columns and diagonals; 0 or 1:
  /// none.
  int bending_distance = 2;
  double bending_stiffness = 0.5;  // their kLST, [0, 1]
  double damping = 0.05;           // kDP, [0, 1]
  double friction = 0.5;           // kDF with the table (whose friction is 1), [0, 1]
  /// The first update with data places the sheet where a soft-max fit of it says (no fall from a
  /// flat start); this is that fit's bandwidth.
  double init_sigma_mm = 20.0;
};

class PhysicsModel final : public PaperModel {
 public:
  /// Throws std::invalid_argument for options out of range.
  PhysicsModel(const markers::SheetLayout& layout, const PhysicsOptions& options = {});
  ~PhysicsModel() override;

  ModelKind kind() const override { return ModelKind::kPhysics; }
  const PaperState& update(const ModelInput& input) override;
  const PaperState& state() const override;
  void reset() override;

  const PhysicsOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace papertrack::models
