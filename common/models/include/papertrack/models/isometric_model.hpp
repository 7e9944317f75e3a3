#pragma once
// The isometric paper model (the third model; docs/isometric.md): a mesh of nodes over the paper
// fitted to every dot ray of every camera (so markers seen by one camera count), kept at its paper
// edge lengths (inextensible), smooth where no dot says otherwise (a weak bending term), and
// warm-started from the previous frame, whose shape it keeps where markers are hidden (a weak
// prior on the previous solution, moved rigidly with the visible markers).
//
// The least-squares problem is solved by a hand-written Gauss-Newton with iteratively reweighted
// Huber weights on the data, whose normal equations are assembled straight into a fixed sparse
// pattern of 3x3 node blocks and solved by a block-sparse Cholesky (the ordering and symbolic
// factorisation made once), or, for comparison, by Ceres (the same residuals, ceres::HuberLoss,
// SPARSE_NORMAL_CHOLESKY). docs/isometric.md has the measured speed and accuracy of both.

#include <memory>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"
#include "papertrack/models/single_view_depth.hpp"

namespace papertrack::models {

enum class IsometricSolver {
  kGaussNewton,  // own IRLS Gauss-Newton on a fixed sparse pattern (the fast default)
  kCeres,        // Ceres Solver, Levenberg-Marquardt, SPARSE_NORMAL_CHOLESKY
};

/// The linear solver of the own Gauss-Newton's normal equations (docs/isometric.md, "Solver").
enum class IsometricLinearSolver {
  kBlockCholesky,   // block-sparse Cholesky of 3x3 node blocks, AMD order (the fast default)
  kSimplicialLdlt,  // Eigen's scalar SimplicialLDLT: the solver before issue 14, for comparison
};

/// Every weight is a standard deviation: a residual of one sigma costs as much as one pixel of
/// reprojection error.
struct IsometricOptions {
  IsometricSolver solver = IsometricSolver::kGaussNewton;
  IsometricLinearSolver linear_solver = IsometricLinearSolver::kBlockCholesky;
  /// Quads per marker pitch of the mesh that is solved for; the output grid (PaperState::surface)
  /// always has grid_size_for(layout, 4) nodes and is interpolated from the solve mesh when it is
  /// coarser.
  int solve_quads_per_marker = 2;
  /// Data: robust (Huber) loss scale of a dot's reprojection error, pixels.
  double huber_px = 1.0;
  /// Inextensibility: length error of the mesh's structural edges (rows and columns), metres.
  double stretch_sigma_m = 0.05e-3;
  /// The same for both diagonals of every quad (its shear), metres. Softer: with diagonals as
  /// stiff as the edges every quad is rigid and the mesh bends only along its rows and columns,
  /// so a fold across the quads' diagonals (a hanging sheet's rolled corners) is out of reach
  /// (test FollowsABendAcrossTheMeshDiagonal; docs/isometric.md).
  double shear_sigma_m = 1e-3;
  /// Bending: the curvature (1/m, from second differences of the nodes) that costs one pixel per
  /// 10 mm x 10 mm of paper. Weak, so that creases and curls follow the dots.
  double curvature_sigma_per_m = 20.0;
  /// Change of curvature along paper x and y (1/m per m, third differences) that costs one pixel
  /// per 10 mm x 10 mm; 0 leaves the term out. It makes a hidden region go on bending as the seen
  /// part next to it does, instead of going on straight.
  double curvature_change_sigma_per_m2 = 0.0;
  /// Memory: a node's offset from the previous solution (moved rigidly with the observed markers)
  /// that costs one pixel per 10 mm x 10 mm of paper, metres. Weak: it matters only where no dot is
  /// seen.
  double prior_sigma_m = 5e-3;
  /// How much of the previous solution's bending the bending term keeps on a warm update: 0 draws
  /// every part towards flat, 1 towards the shape it had (moved rigidly), so that a hidden region
  /// keeps its bends instead of relaxing a little with every update.
  double shape_memory = 1.0;
  /// The same on the first frame, towards the initial shape blended from the marker poses.
  double initial_prior_sigma_m = 20e-3;
  /// Gaussian bandwidth of the first frame's soft-max blend of marker poses, millimetres.
  double initial_blend_sigma_mm = 30.0;
  /// Gauss-Newton iterations refining the rigid motion of the previous shape on this update's rays
  /// (started from the motion of the observed marker centres); 0 keeps the centres' motion.
  int motion_iterations = 5;
  /// Re-seeding on a warm update: where an observed marker's dots reproject on the warm solution
  /// with an RMS error above reseed_px (or, without rays, its pose's centre is farther than
  /// reseed_distance_m from the solution's), the memory holds a wrong shape there (a region first
  /// guessed while hidden, a fast deformation): the nodes near such markers are solved again from
  /// the blend of the marker poses, without memory, for up to cold_iterations, and that solution
  /// is kept when it fits the rays (and edge lengths) better. Without it the Huber-weighted rays,
  /// far off, cannot pull the shape out of its memory (docs/isometric.md). 4 px since the soft
  /// shear (8 px before): the warm solve now follows a fast deformation part of the way, and a
  /// region left 4 mm off stayed under 8 px.
  double reseed_px = 4.0;
  double reseed_distance_m = 10e-3;
  /// The table plane (world z = table_z_m, docs/sim.md: z = 0, z up): no node below it, by a
  /// one-sided residual (node z below the plane, sigma table_sigma_m per 10 mm x 10 mm).
  bool table_plane = true;
  double table_z_m = 0.0;
  double table_sigma_m = 0.1e-3;
  /// Data from marker poses alone (no rays in the input): a dot's 3D point error, metres.
  double point_sigma_m = 0.5e-3;
  /// Iterations of a warm-started update and of the first (cold) one; an update stops earlier
  /// when no node moves more than step_tolerance_m.
  int warm_iterations = 3;
  int cold_iterations = 15;
  double step_tolerance_m = 1e-6;
  /// A cold start (and an update whose rays reach nodes no camera or only one camera had seen,
  /// IsometricSolveStats::support_grew) is settled as a still sheet filmed again would be: after
  /// the solve, up to
  /// cold_settle_passes passes of warm_iterations with the memory of the pass before, until no
  /// node moves more than cold_settle_tolerance_m (the rim beyond the outermost markers otherwise
  /// stays near the first guess's planes on a strongly curved sheet: 20-35 mm, issue 14). 0: off.
  /// Single-view poses (the first guess, the rigid motion of the memory, re-seeding) moved to the
  /// depth their multi-view neighbours give (single_view_depth.hpp); the rays need no depth.
  SingleViewDepthOptions single_view_depth = {};
  int cold_settle_passes = 12;
  double cold_settle_tolerance_m = 0.05e-3;
};

/// What the last solve did (for tests, benchmarks and docs).
struct IsometricSolveStats {
  bool warm = false;  // started from the previous solution
  /// Observed markers the warm solution disagreed with (reseed_px, reseed_distance_m) whose region
  /// was solved afresh, and kept; or not kept, because the fresh solve explained the data worse.
  int markers_reseeded = 0;
  int reseeds_rejected = 0;
  /// This update's rays reached nodes no camera or only one had seen: solved as a cold start
  /// (cold_iterations, then the settling passes) instead of warm_iterations.
  bool support_grew = false;
  /// Nodes of the solve mesh fewer than two cameras' rays have constrained since they last
  /// started afresh, after this update: they keep only the weak memory and bend towards flat.
  int nodes_weakly_held = 0;
  /// The rigid motion the previous shape was moved by before the solve (warm updates).
  double motion_m = 0.0;
  double motion_deg = 0.0;  // observed markers far from the previous shape (reseed_distance_m)
  int iterations = 0;
  int rays_used = 0;
  int rays_rejected = 0;  // unknown id, off the paper, not finite, or behind the camera
  int points_used = 0;    // pose dots used as data when the input had no rays
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double data_rms_px = 0.0;  // RMS reprojection error of the rays used, at the solution
  double solve_duration_s = 0.0;
};

class IsometricModel final : public PaperModel {
 public:
  /// Throws std::invalid_argument when an option is out of range (non-positive sigma, fewer than
  /// one quad per marker, negative iterations).
  explicit IsometricModel(const markers::SheetLayout& layout, IsometricOptions options = {});
  ~IsometricModel() override;

  ModelKind kind() const override { return ModelKind::kIsometric; }
  const PaperState& update(const ModelInput& input) override;
  const PaperState& state() const override;
  void reset() override;

  const IsometricOptions& options() const;
  const IsometricSolveStats& last_solve() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace papertrack::models
