// The isometric model's own solver: Gauss-Newton with iteratively reweighted Huber weights. The
// normal equations are summed straight into a matrix of fixed pattern (3x3 blocks between nodes
// that share a term: the 8 neighbours of a node and the nodes two steps along its row and column,
// three with third differences), so the ordering and symbolic factorisation are made once per mesh
// and each iteration is one pass over the terms and one numeric factorisation.
//
// Two linear solvers (IsometricLinearSolver): a block-sparse Cholesky of 3x3 node blocks (the
// default) and Eigen's scalar SimplicialLDLT on the same matrix (the solver before issue 14, kept
// for comparison; bench/isometric_bench reports both). Profile of the scalar one: 61 % numeric
// factorisation, 29 % assembly; its factorisation indexes every scalar of a pattern whose unit is
// a 3x3 block, and permutes the whole matrix before every factorisation.

#include <Eigen/Cholesky>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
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

// Per node b, the nodes a >= b that share a term with it, ascending.
std::vector<std::vector<int>> coupled_below(const IsoMesh& mesh, bool third_order) {
  std::vector<std::vector<int>> below(static_cast<std::size_t>(mesh.size()));
  for (int b = 0; b < mesh.size(); ++b) {
    const int cb = b % mesh.cols, rb = b / mesh.cols;
    for (int dr = -3; dr <= 3; ++dr) {
      for (int dc = -3; dc <= 3; ++dc) {
        const int c = cb + dc, r = rb + dr;
        if (!coupled(dc, dr, third_order) || c < 0 || r < 0 || c >= mesh.cols || r >= mesh.rows)
          continue;
        const int a = mesh.index(c, r);
        if (a >= b) below[b].push_back(a);
      }
    }
    std::sort(below[b].begin(), below[b].end());
  }
  return below;
}

// The solver before issue 14: the lower triangle as an Eigen sparse matrix, factorised by
// SimplicialLDLT (AMD ordering, symbolic factorisation made once).
class ScalarLdlt {
 public:
  ScalarLdlt(const IsoMesh& mesh, const std::vector<std::vector<int>>& below) : mesh_(mesh) {
    const int n = mesh.size();
    rank_.assign(static_cast<std::size_t>(n) * kKeys, -1);
    std::vector<Eigen::Triplet<double>> entries;
    for (int b = 0; b < n; ++b) {
      const int cb = b % mesh.cols, rb = b / mesh.cols;
      for (std::size_t k = 0; k < below[b].size(); ++k) {
        const int a = below[b][k];
        rank_[static_cast<std::size_t>(b) * kKeys +
              key_of(a % mesh.cols - cb, a / mesh.cols - rb)] = static_cast<int>(k);
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            entries.emplace_back(3 * a + i, 3 * b + j, 1.0);
      }
    }
    hessian_.resize(3 * n, 3 * n);
    hessian_.setFromTriplets(entries.begin(), entries.end());
    hessian_.makeCompressed();
    ldlt_.analyzePattern(hessian_);
  }

  static constexpr bool kKeepsConstantBlocks = false;
  void zero() { std::fill(hessian_.valuePtr(), hessian_.valuePtr() + hessian_.nonZeros(), 0.0); }
  // Adds a symmetric 3x3 block between nodes a and b (either order).
  void add_block(int a, int b, const Eigen::Matrix3d& m) {
    if (a < b) std::swap(a, b);
    const int dc = a % mesh_.cols - b % mesh_.cols, dr = a / mesh_.cols - b / mesh_.cols;
    const int k = rank_[static_cast<std::size_t>(b) * kKeys + key_of(dc, dr)];
    double* values = hessian_.valuePtr();
    const int* outer = hessian_.outerIndexPtr();
    for (int j = 0; j < 3; ++j) {
      double* column = values + outer[3 * b + j] + 3 * k;
      for (int i = 0; i < 3; ++i)
        column[i] += m(i, j);
    }
  }
  // Adds w_i w_j h between the stencil's nodes i and j.
  void add_stencil(const Stencil& s, const Eigen::Matrix3d& h) {
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j <= i; ++j)
        add_block(s.node[i], s.node[j], (s.weight[i] * s.weight[j]) * h);
  }
  template <class Damp>
  void damp(Damp&& damp_value) {
    double* values = hessian_.valuePtr();
    const int* outer = hessian_.outerIndexPtr();
    const int* inner = hessian_.innerIndexPtr();
    for (int col = 0; col < hessian_.cols(); ++col) {
      for (int k = outer[col]; k < outer[col + 1]; ++k) {
        if (inner[k] == col) values[k] = damp_value(values[k]);
      }
    }
  }
  bool factorize() {
    ldlt_.factorize(hessian_);
    return ldlt_.info() == Eigen::Success;
  }
  void solve(const Eigen::VectorXd& rhs, Eigen::VectorXd& x) { x = ldlt_.solve(rhs); }

 private:
  IsoMesh mesh_;
  Eigen::SparseMatrix<double> hessian_;  // lower triangle by node (row node >= column node)
  std::vector<int> rank_;                // per column node and key: position among its rows, or -1
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt_;
};

// Block-sparse Cholesky L L^T of 3x3 node blocks: nodes reordered by AMD on the node graph, the
// pattern of L (with its fill) made once, and the normal equations assembled straight into L's
// storage, which the left-looking numeric factorisation overwrites in place (the matrix is
// assembled afresh before every factorisation). Every update is a fixed-size 3x3 product; nothing
// is indexed per scalar. Definite: the Gauss-Newton matrix plus the damping of assemble().
class BlockCholesky {
 public:
  BlockCholesky(const IsoMesh& mesh, const std::vector<std::vector<int>>& below)
      : cols_(mesh.cols), n_(mesh.size()) {
    node_col_.resize(n_);
    node_row_.resize(n_);
    for (int a = 0; a < n_; ++a) {
      node_col_[a] = a % mesh.cols;
      node_row_[a] = a / mesh.cols;
    }
    order(below);
    symbolic(below);
  }

  // The matrix starts from the blocks that do not depend on the nodes (smoothness and prior),
  // summed once per solve by add_constant(), instead of from zero.
  static constexpr bool kKeepsConstantBlocks = true;
  template <class F>
  void set_constant_blocks(F&& add_constant) {
    std::fill(blocks_.begin(), blocks_.end(), Eigen::Matrix3d::Zero());
    add_constant();
    constant_ = blocks_;
  }
  void zero() { blocks_ = constant_; }
  // Adds m to the matrix at (a, b) and its transpose at (b, a) (once when a == b).
  void add_block(int a, int b, const Eigen::Matrix3d& m) {
    const std::size_t key = static_cast<std::size_t>(b) * kKeys +
                            key_of(node_col_[a] - node_col_[b], node_row_[a] - node_row_[b]);
    Eigen::Matrix3d& block = blocks_[slot_[key]];
    if (transposed_[key])
      block += m.transpose();
    else
      block += m;
  }
  // Adds w_i w_j h between the stencil's nodes i and j; h symmetric. The cell's ten blocks are
  // looked up once per mesh (a stencil's nodes are its cell's corners, node[0] the first).
  void add_stencil(const Stencil& s, const Eigen::Matrix3d& h) {
    const int* slot = &cell_slots_[static_cast<std::size_t>(s.node[0]) * 10];
    int k = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j <= i; ++j)
        blocks_[slot[k++]].noalias() += (s.weight[i] * s.weight[j]) * h;
  }
  template <class Damp>
  void damp(Damp&& damp_value) {
    for (int j = 0; j < n_; ++j) {
      Eigen::Matrix3d& d = blocks_[col_start_[j]];
      for (int i = 0; i < 3; ++i)
        d(i, i) = damp_value(d(i, i));
    }
  }

  bool factorize() {
    const int* target = update_target_.data();
    for (int j = 0; j < n_; ++j) {
      const int begin = col_start_[j], end = col_start_[j + 1];
      // Left-looking: subtract L(i, k) L(j, k)^T for every column k < j with L(j, k) != 0.
      for (int e = row_start_[j]; e < row_start_[j + 1]; ++e) {
        const int k = row_column_[e], s = row_slot_[e];
        const Eigen::Matrix3d ljk_t = blocks_[s].transpose();
        for (int t = s; t < col_start_[k + 1]; ++t)
          blocks_[*target++].noalias() -= blocks_[t] * ljk_t;
      }
      const Eigen::LLT<Eigen::Matrix3d> llt(blocks_[begin]);
      if (llt.info() != Eigen::Success) return false;
      diagonal_inverse_[j] = llt.matrixL().solve(Eigen::Matrix3d::Identity());
      const Eigen::Matrix3d inverse_t = diagonal_inverse_[j].transpose();
      for (int t = begin + 1; t < end; ++t)
        blocks_[t] = (blocks_[t] * inverse_t).eval();
    }
    return true;
  }

  void solve(const Eigen::VectorXd& rhs, Eigen::VectorXd& x) {
    for (int j = 0; j < n_; ++j)
      work_[j] = rhs.segment<3>(3 * old_of_new_[j]);
    for (int j = 0; j < n_; ++j) {
      work_[j] = (diagonal_inverse_[j] * work_[j]).eval();
      for (int t = col_start_[j] + 1; t < col_start_[j + 1]; ++t)
        work_[row_[t]].noalias() -= blocks_[t] * work_[j];
    }
    for (int j = n_ - 1; j >= 0; --j) {
      for (int t = col_start_[j] + 1; t < col_start_[j + 1]; ++t)
        work_[j].noalias() -= blocks_[t].transpose() * work_[row_[t]];
      work_[j] = (diagonal_inverse_[j].transpose() * work_[j]).eval();
    }
    x.resize(3 * n_);
    for (int j = 0; j < n_; ++j)
      x.segment<3>(3 * old_of_new_[j]) = work_[j];
  }

 private:
  // AMD (minimum degree) on the node graph: on the 11 x 13 mesh L has about half the blocks of the
  // banded row-major order.
  void order(const std::vector<std::vector<int>>& below) {
    std::vector<Eigen::Triplet<double>> entries;
    for (int b = 0; b < n_; ++b) {
      for (int a : below[b]) {
        entries.emplace_back(a, b, 1.0);
        entries.emplace_back(b, a, 1.0);
      }
    }
    Eigen::SparseMatrix<double> graph(n_, n_);
    graph.setFromTriplets(entries.begin(), entries.end());
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> new_to_old;
    Eigen::AMDOrdering<int>()(graph, new_to_old);
    old_of_new_.assign(new_to_old.indices().data(), new_to_old.indices().data() + n_);
    new_of_old_.resize(n_);
    for (int j = 0; j < n_; ++j)
      new_of_old_[old_of_new_[j]] = j;
  }

  // Pattern of L by the elimination tree: a column's rows are its own below the diagonal and its
  // children's below itself.
  void symbolic(const std::vector<std::vector<int>>& below) {
    std::vector<std::vector<int>> rows(static_cast<std::size_t>(n_));
    for (int b = 0; b < n_; ++b) {
      for (int a : below[b]) {
        const int p = new_of_old_[a], q = new_of_old_[b];
        if (p != q) rows[std::min(p, q)].push_back(std::max(p, q));
      }
    }
    col_start_.assign(1, 0);
    for (int j = 0; j < n_; ++j) {
      std::vector<int>& r = rows[j];
      std::sort(r.begin(), r.end());
      r.erase(std::unique(r.begin(), r.end()), r.end());
      if (!r.empty()) rows[r.front()].insert(rows[r.front()].end(), r.begin() + 1, r.end());
      row_.push_back(j);
      row_.insert(row_.end(), r.begin(), r.end());
      col_start_.push_back(static_cast<int>(row_.size()));
    }
    // Per row j, the columns k < j where L(j, k) != 0, ascending, with the slot of L(j, k).
    std::vector<std::vector<std::pair<int, int>>> by_row(static_cast<std::size_t>(n_));
    for (int k = 0; k < n_; ++k)
      for (int t = col_start_[k] + 1; t < col_start_[k + 1]; ++t)
        by_row[row_[t]].emplace_back(k, t);
    row_start_.assign(1, 0);
    for (const auto& r : by_row) {
      for (const auto& [k, t] : r) {
        row_column_.push_back(k);
        row_slot_.push_back(t);
      }
      row_start_.push_back(static_cast<int>(row_column_.size()));
    }
    // Where each coupled pair (a, b) of original nodes lives: the block at (max, min) of their new
    // indices, transposed when a comes first.
    slot_.assign(static_cast<std::size_t>(n_) * kKeys, -1);
    transposed_.assign(slot_.size(), 0);
    const auto slot_of = [&](int p, int q) {
      const auto first = row_.begin() + col_start_[q], last = row_.begin() + col_start_[q + 1];
      return static_cast<int>(std::lower_bound(first + 1, last, p) - row_.begin());
    };
    for (int b = 0; b < n_; ++b) {
      for (int a : below[b]) {
        const int p = new_of_old_[a], q = new_of_old_[b];
        const std::size_t ab = static_cast<std::size_t>(b) * kKeys +
                               key_of(node_col_[a] - node_col_[b], node_row_[a] - node_row_[b]);
        const std::size_t ba = static_cast<std::size_t>(a) * kKeys +
                               key_of(node_col_[b] - node_col_[a], node_row_[b] - node_row_[a]);
        if (p == q) {
          slot_[ab] = col_start_[q];
          continue;
        }
        const int s = p > q ? slot_of(p, q) : slot_of(q, p);
        slot_[ab] = slot_[ba] = s;
        transposed_[ab] = p < q;  // H(a, b) stored as the block at (q, p): add its transpose
        transposed_[ba] = p > q;
      }
    }
    // The slot each update of factorize() subtracts from, in the order it runs them.
    std::vector<int> where(static_cast<std::size_t>(n_), 0);
    for (int j = 0; j < n_; ++j) {
      for (int t = col_start_[j]; t < col_start_[j + 1]; ++t)
        where[row_[t]] = t;
      for (int e = row_start_[j]; e < row_start_[j + 1]; ++e)
        for (int t = row_slot_[e]; t < col_start_[row_column_[e] + 1]; ++t)
          update_target_.push_back(where[row_[t]]);
    }
    // Per cell (by its first corner), the blocks between its corners i >= j, in add_stencil's
    // order.
    cell_slots_.assign(static_cast<std::size_t>(n_) * 10, -1);
    for (int a = 0; a < n_; ++a) {
      if (node_col_[a] + 1 >= cols_ || a + cols_ + 1 >= n_) continue;
      const std::array<int, 4> corner = {a, a + 1, a + cols_, a + cols_ + 1};
      int k = 0;
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j <= i; ++j)
          cell_slots_[static_cast<std::size_t>(a) * 10 + k++] =
              slot_[static_cast<std::size_t>(corner[j]) * kKeys +
                    key_of(node_col_[corner[i]] - node_col_[corner[j]],
                           node_row_[corner[i]] - node_row_[corner[j]])];
    }
    blocks_.assign(row_.size(), Eigen::Matrix3d::Zero());
    diagonal_inverse_.assign(static_cast<std::size_t>(n_), Eigen::Matrix3d::Zero());
    work_.assign(static_cast<std::size_t>(n_), Eigen::Vector3d::Zero());
  }

  int cols_ = 0, n_ = 0;
  std::vector<int> node_col_, node_row_;
  std::vector<int> old_of_new_, new_of_old_;
  std::vector<int> slot_;         // per original node b and key of a: block holding H(a, b)
  std::vector<char> transposed_;  // ... as its transpose
  std::vector<int> col_start_;    // per new column: its first block (the diagonal); n + 1
  std::vector<int> row_;          // per block: its new row
  std::vector<int> row_start_;    // per new row: its entries in row_column_ and row_slot_
  std::vector<int> row_column_, row_slot_;
  std::vector<Eigen::Matrix3d> constant_;          // see set_constant_blocks()
  std::vector<Eigen::Matrix3d> blocks_;            // the matrix's lower blocks, then L's
  std::vector<Eigen::Matrix3d> diagonal_inverse_;  // L(j, j)^-1
  std::vector<int> cell_slots_;     // per cell's first corner: its ten blocks (add_stencil)
  std::vector<int> update_target_;  // per update of factorize(), in order: the slot it changes
  std::vector<Eigen::Vector3d> work_;
};

// The blocks of the terms whose matrix does not depend on x: the smoothness (fixed for a mesh) and
// the prior (fixed for a solve).
template <class Hessian>
void add_constant_blocks(const IsoProblem& p, bool prior, Hessian& hessian) {
  for (const LinearTerm& t : p.smoothness) {
    for (int i = 0; i < t.count; ++i)
      for (int j = 0; j <= i; ++j)
        hessian.add_block(t.node[i], t.node[j],
                          Eigen::Matrix3d::Identity() * (t.coefficient[i] * t.coefficient[j]));
  }
  if (!prior) return;
  for (std::size_t i = 0; i < p.prior_weight.size(); ++i) {
    hessian.add_block(static_cast<int>(i), static_cast<int>(i),
                      Eigen::Matrix3d::Identity() * (p.prior_weight[i] * p.prior_weight[i]));
  }
}

// Normal equations (into hessian and gradient; the matrix only when with_hessian) and the cost
// (0.5 sum rho) at x. A Hessian that keeps the constant blocks (kKeepsConstantBlocks) starts from
// them (zero()); the others get them summed in every time.
template <class Hessian>
double assemble(const IsoProblem& p, const std::vector<Eigen::Vector3d>& x, Hessian& hessian,
                Eigen::VectorXd& gradient, bool with_hessian) {
  if (with_hessian) hessian.zero();
  gradient.setZero();
  double cost = 0.0;
  const double k2 = p.huber * p.huber;
  const auto add_gradient = [&](int a, const Eigen::Vector3d& v) {
    gradient.template segment<3>(3 * a) += v;
  };
  const auto add_stencil = [&](const Stencil& s, const Eigen::Matrix3d& h,
                               const Eigen::Vector3d& g) {
    for (int i = 0; i < 4; ++i)
      add_gradient(s.node[i], s.weight[i] * g);
    if (with_hessian) hessian.add_stencil(s, h);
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
  for (const EdgeTerm& e : p.edges) {
    const Eigen::Vector3d d = x[e.a] - x[e.b];
    const double length = d.norm();
    if (!(length > 1e-12)) continue;
    const Eigen::Vector3d u = d / length;
    const double ew = p.edge_weight(e);
    const double r = ew * (length - e.length_m);
    cost += r * r;
    if (with_hessian) {
      const Eigen::Matrix3d h = ew * ew * u * u.transpose();
      hessian.add_block(e.a, e.a, h);
      hessian.add_block(e.b, e.b, h);
      hessian.add_block(e.a, e.b, -h);
    }
    add_gradient(e.a, (ew * r) * u);
    add_gradient(e.b, -(ew * r) * u);
  }
  for (std::size_t term = 0; term < p.smoothness.size(); ++term) {
    const LinearTerm& t = p.smoothness[term];
    const Eigen::Vector3d r = smoothness_residual(p, term, x);
    cost += r.squaredNorm();
    for (int i = 0; i < t.count; ++i)
      add_gradient(t.node[i], t.coefficient[i] * r);
  }
  const bool prior = p.prior_m.size() == x.size() && p.prior_weight.size() == x.size();
  if (prior) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double w2 = p.prior_weight[i] * p.prior_weight[i];
      const Eigen::Vector3d d = x[i] - p.prior_m[i];
      cost += w2 * d.squaredNorm();
      add_gradient(static_cast<int>(i), w2 * d);
    }
  }
  if (with_hessian && !Hessian::kKeepsConstantBlocks) add_constant_blocks(p, prior, hessian);
  if (p.table) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    h(2, 2) = p.table_weight * p.table_weight;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double r = table_residual(p, x[i]);
      if (r == 0.0) continue;
      cost += r * r;
      if (with_hessian) hessian.add_block(static_cast<int>(i), static_cast<int>(i), h);
      add_gradient(static_cast<int>(i), Eigen::Vector3d(0, 0, p.table_weight * r));
    }
  }
  // A trace of Marquardt damping keeps the factorisation definite where a term degenerates.
  if (with_hessian) hessian.damp([](double v) { return v * (1.0 + 1e-9) + 1e-9; });
  return 0.5 * cost;
}

// IRLS Gauss-Newton with backtracking on the cost. lazy_hessian: the matrix is not assembled at a
// trial point after which no step follows (the last iteration, or a step below the tolerance):
// the same iterates, one assembly fewer per solve.
template <class Hessian>
SolveResult gauss_newton(const IsoProblem& problem, std::vector<Eigen::Vector3d>& x,
                         int max_iterations, double step_tolerance_m, Hessian& hessian,
                         Eigen::VectorXd& gradient, Eigen::VectorXd& step,
                         std::vector<Eigen::Vector3d>& trial, bool lazy_hessian) {
  SolveResult result;
  if constexpr (Hessian::kKeepsConstantBlocks) {
    hessian.set_constant_blocks([&] {
      add_constant_blocks(
          problem, problem.prior_m.size() == x.size() && problem.prior_weight.size() == x.size(),
          hessian);
    });
  }
  double cost = assemble(problem, x, hessian, gradient, true);
  result.initial_cost = result.final_cost = cost;
  if (!std::isfinite(cost)) {
    result.ok = false;
    return result;
  }
  trial.resize(x.size());
  for (int it = 0; it < max_iterations; ++it) {
    if (!hessian.factorize()) {
      result.ok = false;
      break;
    }
    hessian.solve(-gradient, step);
    if (!step.allFinite()) {
      result.ok = false;
      break;
    }
    ++result.iterations;
    const double largest_step = step.cwiseAbs().maxCoeff();
    // Backtracking: the Gauss-Newton step of a stiff length term can overshoot from a poor start.
    double alpha = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < 6 && !accepted; ++halving, alpha *= 0.5) {
      for (std::size_t i = 0; i < x.size(); ++i)
        trial[i] = x[i] + alpha * step.segment<3>(3 * static_cast<Eigen::Index>(i));
      const bool last = it + 1 == max_iterations || alpha * largest_step < step_tolerance_m;
      const double trial_cost =
          assemble(problem, trial, hessian, gradient, !(lazy_hessian && last));
      if (trial_cost <= cost) {
        accepted = true;
        cost = trial_cost;
        x.swap(trial);
      }
    }
    if (!accepted) break;
    // alpha was halved once more after acceptance.
    const double moved = 2.0 * alpha * largest_step;
    if (moved < step_tolerance_m) break;
  }
  result.final_cost = cost;
  return result;
}

}  // namespace

struct GaussNewtonSolver::Impl {
  std::unique_ptr<BlockCholesky> block;
  std::unique_ptr<ScalarLdlt> scalar;
  Eigen::VectorXd gradient, step;
  std::vector<Eigen::Vector3d> trial;
};

GaussNewtonSolver::GaussNewtonSolver(const IsoMesh& mesh, bool third_order,
                                     IsometricLinearSolver linear_solver)
    : impl_(std::make_unique<Impl>()) {
  const std::vector<std::vector<int>> below = coupled_below(mesh, third_order);
  if (linear_solver == IsometricLinearSolver::kBlockCholesky)
    impl_->block = std::make_unique<BlockCholesky>(mesh, below);
  else
    impl_->scalar = std::make_unique<ScalarLdlt>(mesh, below);
  impl_->gradient.resize(3 * mesh.size());
  impl_->step.resize(3 * mesh.size());
}
GaussNewtonSolver::~GaussNewtonSolver() = default;

SolveResult GaussNewtonSolver::solve(const IsoProblem& problem, std::vector<Eigen::Vector3d>& x,
                                     int max_iterations, double step_tolerance_m) {
  Impl& m = *impl_;
  // The scalar path is the solver as it was before issue 14, every trial point assembled in full.
  if (m.block)
    return gauss_newton(problem, x, max_iterations, step_tolerance_m, *m.block, m.gradient, m.step,
                        m.trial, true);
  return gauss_newton(problem, x, max_iterations, step_tolerance_m, *m.scalar, m.gradient, m.step,
                      m.trial, false);
}

}  // namespace papertrack::models::detail
