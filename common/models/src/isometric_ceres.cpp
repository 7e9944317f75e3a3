// The isometric problem handed to Ceres, for comparison with the own Gauss-Newton
// (docs/isometric.md): the same residuals with analytic Jacobians, ceres::HuberLoss on the data,
// Levenberg-Marquardt with SPARSE_NORMAL_CHOLESKY. The only translation unit of the models library
// that includes Ceres.

#include <ceres/ceres.h>

#include <algorithm>

#include "isometric_problem.hpp"

namespace papertrack::models::detail {
namespace {

using RowJacobian = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>;

Eigen::Vector3d node(const double* const* parameters, int k) {
  return Eigen::Map<const Eigen::Vector3d>(parameters[k]);
}

class RayCost final : public ceres::SizedCostFunction<2, 3, 3, 3, 3> {
 public:
  explicit RayCost(const RayTerm& term) : t_(term) {}
  bool Evaluate(const double* const* parameters, double* residuals,
                double** jacobians) const override {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k)
      p += t_.at.weight[k] * node(parameters, k);
    const Eigen::Vector3d v = p - t_.origin_m;
    const double s = t_.direction.dot(v);
    if (!(s > kMinRayDepthM)) return false;
    const double a1 = t_.u1.dot(v), a2 = t_.u2.dot(v), f = t_.focal_px / s;
    residuals[0] = f * a1;
    residuals[1] = f * a2;
    if (jacobians != nullptr) {
      const Eigen::Vector3d j1 = f * (t_.u1 - (a1 / s) * t_.direction);
      const Eigen::Vector3d j2 = f * (t_.u2 - (a2 / s) * t_.direction);
      for (int k = 0; k < 4; ++k) {
        if (jacobians[k] == nullptr) continue;
        RowJacobian j(jacobians[k], 2, 3);
        j.row(0) = t_.at.weight[k] * j1.transpose();
        j.row(1) = t_.at.weight[k] * j2.transpose();
      }
    }
    return true;
  }

 private:
  RayTerm t_;
};

class PointCost final : public ceres::SizedCostFunction<3, 3, 3, 3, 3> {
 public:
  PointCost(const PointTerm& term, double weight) : t_(term), w_(weight) {}
  bool Evaluate(const double* const* parameters, double* residuals,
                double** jacobians) const override {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k)
      p += t_.at.weight[k] * node(parameters, k);
    Eigen::Map<Eigen::Vector3d> out(residuals);
    out = w_ * (p - t_.target_m);
    if (jacobians != nullptr) {
      for (int k = 0; k < 4; ++k) {
        if (jacobians[k] == nullptr) continue;
        RowJacobian(jacobians[k], 3, 3) = Eigen::Matrix3d::Identity() * (w_ * t_.at.weight[k]);
      }
    }
    return true;
  }

 private:
  PointTerm t_;
  double w_;
};

class EdgeCost final : public ceres::SizedCostFunction<1, 3, 3> {
 public:
  EdgeCost(double length_m, double weight) : length_m_(length_m), w_(weight) {}
  bool Evaluate(const double* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Vector3d d = node(parameters, 0) - node(parameters, 1);
    const double length = d.norm();
    if (!(length > 1e-12)) return false;
    residuals[0] = w_ * (length - length_m_);
    const Eigen::Vector3d u = (w_ / length) * d;
    if (jacobians != nullptr) {
      if (jacobians[0] != nullptr) std::copy(u.data(), u.data() + 3, jacobians[0]);
      if (jacobians[1] != nullptr) {
        const Eigen::Vector3d minus = -u;
        std::copy(minus.data(), minus.data() + 3, jacobians[1]);
      }
    }
    return true;
  }

 private:
  double length_m_, w_;
};

class LinearCost final : public ceres::CostFunction {
 public:
  LinearCost(const LinearTerm& term, const Eigen::Vector3d& reference)
      : t_(term), reference_(reference) {
    set_num_residuals(3);
    for (int k = 0; k < t_.count; ++k)
      mutable_parameter_block_sizes()->push_back(3);
  }
  bool Evaluate(const double* const* parameters, double* residuals,
                double** jacobians) const override {
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    for (int k = 0; k < t_.count; ++k)
      r += t_.coefficient[k] * node(parameters, k);
    Eigen::Map<Eigen::Vector3d> out(residuals);
    out = r - reference_;
    if (jacobians != nullptr) {
      for (int k = 0; k < t_.count; ++k) {
        if (jacobians[k] == nullptr) continue;
        RowJacobian(jacobians[k], 3, 3) = Eigen::Matrix3d::Identity() * t_.coefficient[k];
      }
    }
    return true;
  }

 private:
  LinearTerm t_;
  Eigen::Vector3d reference_;
};

class PriorCost final : public ceres::SizedCostFunction<3, 3> {
 public:
  PriorCost(const Eigen::Vector3d& prior, double weight) : prior_(prior), w_(weight) {}
  bool Evaluate(const double* const* parameters, double* residuals,
                double** jacobians) const override {
    Eigen::Map<Eigen::Vector3d> out(residuals);
    out = w_ * (node(parameters, 0) - prior_);
    if (jacobians != nullptr && jacobians[0] != nullptr)
      RowJacobian(jacobians[0], 3, 3) = Eigen::Matrix3d::Identity() * w_;
    return true;
  }

 private:
  Eigen::Vector3d prior_;
  double w_;
};

// One-sided: zero (and a zero Jacobian) on or above the plane.
class TableCost final : public ceres::SizedCostFunction<1, 3> {
 public:
  TableCost(double z_m, double weight) : z_(z_m), w_(weight) {}
  bool Evaluate(const double* const* parameters, double* residuals,
                double** jacobians) const override {
    const double below = parameters[0][2] < z_ ? 1.0 : 0.0;
    residuals[0] = below * w_ * (parameters[0][2] - z_);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      jacobians[0][0] = jacobians[0][1] = 0.0;
      jacobians[0][2] = below * w_;
    }
    return true;
  }

 private:
  double z_, w_;
};

}  // namespace

SolveResult solve_with_ceres(const IsoProblem& p, std::vector<Eigen::Vector3d>& x,
                             int max_iterations, double step_tolerance_m) {
  SolveResult result;
  result.initial_cost = total_cost(p, x);
  // The loss outlives the problem, which does not own it (one loss for every data residual).
  ceres::HuberLoss huber(p.huber);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const auto at = [&](int i) { return x[static_cast<std::size_t>(i)].data(); };
  for (const RayTerm& t : p.rays) {
    problem.AddResidualBlock(new RayCost(t), &huber, at(t.at.node[0]), at(t.at.node[1]),
                             at(t.at.node[2]), at(t.at.node[3]));
  }
  for (const PointTerm& t : p.points) {
    problem.AddResidualBlock(new PointCost(t, p.point_weight), &huber, at(t.at.node[0]),
                             at(t.at.node[1]), at(t.at.node[2]), at(t.at.node[3]));
  }
  for (const EdgeTerm& e : p.edges)
    problem.AddResidualBlock(new EdgeCost(e.length_m, p.edge_weight(e)), nullptr, at(e.a), at(e.b));
  std::vector<double*> blocks;
  for (std::size_t i = 0; i < p.smoothness.size(); ++i) {
    const LinearTerm& t = p.smoothness[i];
    blocks.clear();
    for (int k = 0; k < t.count; ++k)
      blocks.push_back(at(t.node[k]));
    const Eigen::Vector3d reference =
        i < p.smoothness_reference.size() ? p.smoothness_reference[i] : Eigen::Vector3d::Zero();
    problem.AddResidualBlock(new LinearCost(t, reference), nullptr, blocks);
  }
  if (p.prior_m.size() == x.size() && p.prior_weight.size() == x.size()) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (p.prior_weight[i] > 0)
        problem.AddResidualBlock(new PriorCost(p.prior_m[i], p.prior_weight[i]), nullptr,
                                 x[i].data());
    }
  }
  if (p.table) {
    for (std::size_t i = 0; i < x.size(); ++i)
      problem.AddResidualBlock(new TableCost(p.table_z_m, p.table_weight), nullptr, x[i].data());
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = max_iterations;
  options.parameter_tolerance = step_tolerance_m * 1e-3;
  options.function_tolerance = 1e-9;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  result.iterations = static_cast<int>(summary.iterations.size()) - 1;
  result.final_cost = summary.final_cost;
  result.ok = summary.IsSolutionUsable();
  return result;
}

}  // namespace papertrack::models::detail
