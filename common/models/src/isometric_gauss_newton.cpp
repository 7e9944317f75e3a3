// The isometric model's own solver: Gauss-Newton with iteratively reweighted Huber weights. The
// normal equations are summed straight into a sparse matrix of fixed pattern (3x3 blocks between
// nodes that share a term: the 8 neighbours of a node and the nodes two steps along its row and
// column, three with third differences), so the ordering and symbolic factorisation of
// SimplicialLDLT are made once per mesh and each iteration is one pass over the terms and one
// numeric factorisation.

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>

#include "isometric_problem.hpp"

namespace papertrack::models::detail {
namespace {

// Neighbour offsets (dc, dr) coupled by some term; a node's key is (dr + 3) * 7 + (dc + 3).
constexpr int kKeys = 49;
constexpr int key_of(int dc, int dr) {
  return (dr + 3) * 7 + (dc + 3);
}
bool coupled(int dc, int dr, bool third_order) {
  const int reach = third_order ? 3 : 2;
  return (std::abs(dc) <= 1 && std::abs(dr) <= 1) || (dc == 0 && std::abs(dr) <= reach) ||
         (dr == 0 && std::abs(dc) <= reach);
}

}  // namespace

struct GaussNewtonSolver::Impl {
  IsoMesh mesh;
  Eigen::SparseMatrix<double> hessian;  // lower triangle by node (row node >= column node)
  std::vector<int> rank;                // per column node and key: position among its rows, or -1
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt;
  Eigen::VectorXd gradient, step;
  std::vector<Eigen::Vector3d> trial;

  Impl(const IsoMesh& m, bool third_order) : mesh(m) {
    const int n = mesh.size();
    rank.assign(static_cast<std::size_t>(n) * kKeys, -1);
    std::vector<Eigen::Triplet<double>> entries;
    std::vector<int> below;
    for (int b = 0; b < n; ++b) {
      const int cb = b % mesh.cols, rb = b / mesh.cols;
      below.clear();
      for (int dr = -3; dr <= 3; ++dr) {
        for (int dc = -3; dc <= 3; ++dc) {
          const int c = cb + dc, r = rb + dr;
          if (!coupled(dc, dr, third_order) || c < 0 || r < 0 || c >= mesh.cols || r >= mesh.rows)
            continue;
          const int a = mesh.index(c, r);
          if (a >= b) below.push_back(a);
        }
      }
      std::sort(below.begin(), below.end());
      for (std::size_t k = 0; k < below.size(); ++k) {
        const int a = below[k];
        rank[static_cast<std::size_t>(b) * kKeys + key_of(a % mesh.cols - cb, a / mesh.cols - rb)] =
            static_cast<int>(k);
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            entries.emplace_back(3 * a + i, 3 * b + j, 1.0);
      }
    }
    hessian.resize(3 * n, 3 * n);
    hessian.setFromTriplets(entries.begin(), entries.end());
    hessian.makeCompressed();
    ldlt.analyzePattern(hessian);
    gradient.resize(3 * n);
    step.resize(3 * n);
  }

  // Adds a symmetric 3x3 block between nodes a and b (either order).
  void add_block(int a, int b, const Eigen::Matrix3d& m) {
    if (a < b) std::swap(a, b);
    const int dc = a % mesh.cols - b % mesh.cols, dr = a / mesh.cols - b / mesh.cols;
    const int k = rank[static_cast<std::size_t>(b) * kKeys + key_of(dc, dr)];
    double* values = hessian.valuePtr();
    const int* outer = hessian.outerIndexPtr();
    for (int j = 0; j < 3; ++j) {
      double* column = values + outer[3 * b + j] + 3 * k;
      for (int i = 0; i < 3; ++i)
        column[i] += m(i, j);
    }
  }
  void add_diagonal(int a, double value) { add_block(a, a, Eigen::Matrix3d::Identity() * value); }
  void add_gradient(int a, const Eigen::Vector3d& v) { gradient.segment<3>(3 * a) += v; }

  // Normal equations and cost (0.5 sum rho) at x.
  double assemble(const IsoProblem& p, const std::vector<Eigen::Vector3d>& x) {
    std::fill(hessian.valuePtr(), hessian.valuePtr() + hessian.nonZeros(), 0.0);
    gradient.setZero();
    double cost = 0.0;
    const double k2 = p.huber * p.huber;
    const auto add_stencil = [&](const Stencil& s, const Eigen::Matrix3d& h,
                                 const Eigen::Vector3d& g) {
      for (int i = 0; i < 4; ++i) {
        add_gradient(s.node[i], s.weight[i] * g);
        for (int j = 0; j <= i; ++j)
          add_block(s.node[i], s.node[j], (s.weight[i] * s.weight[j]) * h);
      }
    };
    for (const RayTerm& t : p.rays) {
      const Eigen::Vector3d v = geometry::interpolate(t.at, x) - t.origin_m;
      const double s = t.direction.dot(v);
      if (!(s > kMinRayDepthM)) continue;
      const double a1 = t.u1.dot(v), a2 = t.u2.dot(v), f = t.focal_px / s;
      const double r1 = f * a1, r2 = f * a2, e2 = r1 * r1 + r2 * r2;
      const double w = e2 <= k2 ? 1.0 : p.huber / std::sqrt(e2);
      cost += huber_rho(e2, p.huber);
      const Eigen::Vector3d j1 = f * (t.u1 - (a1 / s) * t.direction);
      const Eigen::Vector3d j2 = f * (t.u2 - (a2 / s) * t.direction);
      add_stencil(t.at, w * (j1 * j1.transpose() + j2 * j2.transpose()), w * (r1 * j1 + r2 * j2));
    }
    const double pw2 = p.point_weight * p.point_weight;
    for (const PointTerm& t : p.points) {
      const Eigen::Vector3d r = p.point_weight * (geometry::interpolate(t.at, x) - t.target_m);
      const double e2 = r.squaredNorm();
      const double w = e2 <= k2 ? 1.0 : p.huber / std::sqrt(e2);
      cost += huber_rho(e2, p.huber);
      add_stencil(t.at, Eigen::Matrix3d::Identity() * (w * pw2), (w * p.point_weight) * r);
    }
    const double sw2 = p.stretch_weight * p.stretch_weight;
    for (const EdgeTerm& e : p.edges) {
      const Eigen::Vector3d d = x[e.a] - x[e.b];
      const double length = d.norm();
      if (!(length > 1e-12)) continue;
      const Eigen::Vector3d u = d / length;
      const double r = p.stretch_weight * (length - e.length_m);
      cost += r * r;
      const Eigen::Matrix3d h = sw2 * u * u.transpose();
      add_block(e.a, e.a, h);
      add_block(e.b, e.b, h);
      add_block(e.a, e.b, -h);
      add_gradient(e.a, (p.stretch_weight * r) * u);
      add_gradient(e.b, -(p.stretch_weight * r) * u);
    }
    for (std::size_t term = 0; term < p.smoothness.size(); ++term) {
      const LinearTerm& t = p.smoothness[term];
      const Eigen::Vector3d r = smoothness_residual(p, term, x);
      cost += r.squaredNorm();
      for (int i = 0; i < t.count; ++i) {
        add_gradient(t.node[i], t.coefficient[i] * r);
        for (int j = 0; j <= i; ++j)
          add_block(t.node[i], t.node[j],
                    Eigen::Matrix3d::Identity() * (t.coefficient[i] * t.coefficient[j]));
      }
    }
    if (p.prior_m.size() == x.size() && p.prior_weight.size() == x.size()) {
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double w2 = p.prior_weight[i] * p.prior_weight[i];
        const Eigen::Vector3d d = x[i] - p.prior_m[i];
        cost += w2 * d.squaredNorm();
        add_diagonal(static_cast<int>(i), w2);
        add_gradient(static_cast<int>(i), w2 * d);
      }
    }
    if (p.table) {
      Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
      h(2, 2) = p.table_weight * p.table_weight;
      for (std::size_t i = 0; i < x.size(); ++i) {
        const double r = table_residual(p, x[i]);
        if (r == 0.0) continue;
        cost += r * r;
        add_block(static_cast<int>(i), static_cast<int>(i), h);
        add_gradient(static_cast<int>(i), Eigen::Vector3d(0, 0, p.table_weight * r));
      }
    }
    // A trace of Marquardt damping keeps the factorisation definite where a term degenerates.
    double* values = hessian.valuePtr();
    const int* outer = hessian.outerIndexPtr();
    const int* inner = hessian.innerIndexPtr();
    for (int col = 0; col < hessian.cols(); ++col) {
      for (int k = outer[col]; k < outer[col + 1]; ++k) {
        if (inner[k] == col) values[k] = values[k] * (1.0 + 1e-9) + 1e-9;
      }
    }
    return 0.5 * cost;
  }
};

GaussNewtonSolver::GaussNewtonSolver(const IsoMesh& mesh, bool third_order)
    : impl_(std::make_unique<Impl>(mesh, third_order)) {}
GaussNewtonSolver::~GaussNewtonSolver() = default;

SolveResult GaussNewtonSolver::solve(const IsoProblem& problem, std::vector<Eigen::Vector3d>& x,
                                     int max_iterations, double step_tolerance_m) {
  Impl& m = *impl_;
  SolveResult result;
  double cost = m.assemble(problem, x);
  result.initial_cost = result.final_cost = cost;
  if (!std::isfinite(cost)) {
    result.ok = false;
    return result;
  }
  m.trial.resize(x.size());
  for (int it = 0; it < max_iterations; ++it) {
    m.ldlt.factorize(m.hessian);
    if (m.ldlt.info() != Eigen::Success) {
      result.ok = false;
      break;
    }
    m.step = m.ldlt.solve(-m.gradient);
    if (!m.step.allFinite()) {
      result.ok = false;
      break;
    }
    ++result.iterations;
    // Backtracking: the Gauss-Newton step of a stiff length term can overshoot from a poor start.
    double alpha = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < 6 && !accepted; ++halving, alpha *= 0.5) {
      for (std::size_t i = 0; i < x.size(); ++i)
        m.trial[i] = x[i] + alpha * m.step.segment<3>(3 * static_cast<Eigen::Index>(i));
      const double trial_cost = m.assemble(problem, m.trial);
      if (trial_cost <= cost) {
        accepted = true;
        cost = trial_cost;
        x.swap(m.trial);
      }
    }
    if (!accepted) break;
    // alpha was halved once more after acceptance.
    const double moved = 2.0 * alpha * m.step.cwiseAbs().maxCoeff();
    if (moved < step_tolerance_m) break;
  }
  result.final_cost = cost;
  return result;
}

}  // namespace papertrack::models::detail
