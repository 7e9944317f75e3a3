#pragma once
// The isometric model's least-squares problem (docs/isometric.md) and its two solvers: the
// residuals are defined once here, evaluated by the hand-written Gauss-Newton
// (isometric_gauss_newton.cpp) and wrapped as Ceres cost functions (isometric_ceres.cpp).
// Private to the models library.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "papertrack/geometry/grid_interpolation.hpp"
#include "papertrack/models/isometric_model.hpp"

namespace papertrack::models::detail {

/// A regular cols x rows node mesh over the paper, row-major (node (c, r) at r * cols + c).
struct IsoMesh {
  int cols = 0;
  int rows = 0;
  double width_mm = 0.0;
  double height_mm = 0.0;

  int size() const { return cols * rows; }
  int index(int c, int r) const { return r * cols + c; }
  double hx_m() const { return width_mm * 1e-3 / (cols - 1); }
  double hy_m() const { return height_mm * 1e-3 / (rows - 1); }
  Eigen::Vector2d paper_mm(int i) const {
    return {width_mm * (i % cols) / (cols - 1), height_mm * (i / cols) / (rows - 1)};
  }
  geometry::RegularGrid grid() const {
    return {cols, rows, Eigen::Vector2d::Zero(), Eigen::Vector2d(width_mm, height_mm)};
  }
};

/// A paper point as a bilinear combination of the four nodes of its cell; its point is
/// geometry::interpolate(stencil, nodes).
using Stencil = geometry::BilinearStencil;
/// The stencil of a paper point; the point is clamped to the paper.
inline Stencil stencil_at(const IsoMesh& mesh, const Eigen::Vector2d& paper_mm) {
  return geometry::bilinear_stencil(mesh.grid(), paper_mm);
}

/// One dot ray. Residual (pixels): focal_px * (u1.v, u2.v) / (d.v) with v = point - origin, u1 and
/// u2 unit and perpendicular to d: the reprojection error of a pinhole looking along the ray.
struct RayTerm {
  Stencil at;
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d u1 = Eigen::Vector3d::UnitX();
  Eigen::Vector3d u2 = Eigen::Vector3d::UnitY();
  double focal_px = 1.0;
};
/// A ray term with its perpendicular basis; direction must be unit.
RayTerm make_ray_term(const Stencil& at, const Eigen::Vector3d& origin_m,
                      const Eigen::Vector3d& direction, double focal_px);
/// Rays whose point is closer than this along the ray (or behind the camera) are left out of an
/// evaluation: their residual is meaningless.
inline constexpr double kMinRayDepthM = 1e-2;

/// A 3D point the surface should pass through (pose dots, when there are no rays). Residual:
/// (point - target) * point_weight.
struct PointTerm {
  Stencil at;
  Eigen::Vector3d target_m = Eigen::Vector3d::Zero();
};

/// Inextensibility: (|x_a - x_b| - length) * stretch_weight (diagonals: shear_weight).
struct EdgeTerm {
  int a = 0, b = 0;
  double length_m = 0.0;
  bool diagonal = false;  // a quad's diagonal: weighted by IsoProblem::shear_weight instead
};

/// Smoothness: weight * sum_k coefficient_k x_node_k (a second difference, the mixed one or a
/// third difference, already divided by the node spacings and multiplied by its weight).
struct LinearTerm {
  std::array<int, 4> node{};
  std::array<double, 4> coefficient{};
  int count = 0;  // 3 (second difference) or 4 (mixed, third difference)
};

struct IsoProblem {
  IsoMesh mesh;
  // Fixed for a mesh.
  std::vector<EdgeTerm> edges;
  std::vector<LinearTerm> smoothness;  // coefficients include the bending weight
  /// Per smoothness term, the value it is drawn to (its residual is sum_k c_k x_k - reference):
  /// zero (flat) on a cold start, the previous shape's on a warm one, so that a hidden region
  /// keeps its bends instead of relaxing towards flat. Empty: all zero.
  std::vector<Eigen::Vector3d> smoothness_reference;
  // Per update.
  std::vector<RayTerm> rays;
  std::vector<PointTerm> points;
  std::vector<Eigen::Vector3d> prior_m;  // one per node
  std::vector<double> prior_weight;      // one per node (empty: no prior)
  /// One-sided table plane: residual table_weight * (z - table_z_m) for every node below it.
  bool table = false;
  double table_z_m = 0.0;
  double table_weight = 1.0;
  double huber = 1.0;  // on rays (px) and points (point_weight units)
  double stretch_weight = 1.0;
  double shear_weight = 1.0;  // the quads' diagonals
  double edge_weight(const EdgeTerm& e) const { return e.diagonal ? shear_weight : stretch_weight; }
  double point_weight = 1.0;
};

/// The mesh's edges (structural and both diagonals) and smoothness terms: second differences
/// (thin plate) with bending_weight, third differences along rows and columns (change of
/// curvature) with curvature_change_weight when it is > 0.
void add_regularisers(IsoProblem& problem, double bending_weight, double curvature_change_weight);

/// Huber loss of a residual norm e with scale k: e^2 inside, 2 k e - k^2 outside (Ceres' rho).
inline double huber_rho(double e2, double k) {
  return e2 <= k * k ? e2 : 2.0 * k * std::sqrt(e2) - k * k;
}

/// Sets smoothness_reference to a fraction of the smoothness terms' values at nodes x: per term,
/// the smallest node_fraction of its nodes (all zero: flat, the cold start).
void set_smoothness_reference(IsoProblem& problem, const std::vector<Eigen::Vector3d>& x,
                              const std::vector<double>& node_fraction);

/// The table term's residual of a node (zero on or above the plane).
inline double table_residual(const IsoProblem& p, const Eigen::Vector3d& x) {
  return p.table && x.z() < p.table_z_m ? p.table_weight * (x.z() - p.table_z_m) : 0.0;
}

inline Eigen::Vector3d smoothness_residual(const IsoProblem& p, std::size_t term,
                                           const std::vector<Eigen::Vector3d>& x) {
  const LinearTerm& t = p.smoothness[term];
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (int k = 0; k < t.count; ++k)
    r += t.coefficient[k] * x[t.node[k]];
  if (term < p.smoothness_reference.size()) r -= p.smoothness_reference[term];
  return r;
}

/// 0.5 * sum of rho over the data terms (rays and points) and the edge terms, at nodes x: how
/// well a shape explains the observations as an inextensible sheet, for comparing two solutions.
double data_cost(const IsoProblem& problem, const std::vector<Eigen::Vector3d>& x);

/// 0.5 * sum of rho over every term (the Ceres cost), at nodes x.
double total_cost(const IsoProblem& problem, const std::vector<Eigen::Vector3d>& x);

struct SolveResult {
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  bool ok = true;  // false when the linear solve failed or the result is not finite
};

/// The Gauss-Newton solver for one mesh: the sparse pattern and its symbolic factorisation are
/// made once, in the constructor.
class GaussNewtonSolver {
 public:
  /// third_order: the problem has third differences (nodes three apart along rows and columns).
  GaussNewtonSolver(const IsoMesh& mesh, bool third_order, IsometricLinearSolver linear_solver);
  ~GaussNewtonSolver();
  GaussNewtonSolver(const GaussNewtonSolver&) = delete;
  GaussNewtonSolver& operator=(const GaussNewtonSolver&) = delete;

  /// Improves x in place: at most max_iterations IRLS Gauss-Newton steps with backtracking,
  /// stopping when no node moves more than step_tolerance_m.
  SolveResult solve(const IsoProblem& problem, std::vector<Eigen::Vector3d>& x, int max_iterations,
                    double step_tolerance_m);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The same problem solved by Ceres (Levenberg-Marquardt, SPARSE_NORMAL_CHOLESKY, HuberLoss).
SolveResult solve_with_ceres(const IsoProblem& problem, std::vector<Eigen::Vector3d>& x,
                             int max_iterations, double step_tolerance_m);

}  // namespace papertrack::models::detail
