#include "isometric_problem.hpp"

#include <Eigen/Geometry>
#include <algorithm>

namespace papertrack::models::detail {

RayTerm make_ray_term(const Stencil& at, const Eigen::Vector3d& origin_m,
                      const Eigen::Vector3d& direction, double focal_px) {
  RayTerm t;
  t.at = at;
  t.origin_m = origin_m;
  t.direction = direction;
  const Eigen::Vector3d helper =
      std::abs(direction.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  t.u1 = helper.cross(direction).normalized();
  t.u2 = direction.cross(t.u1);
  t.focal_px = focal_px;
  return t;
}

void add_regularisers(IsoProblem& problem, double bending_weight, double curvature_change_weight) {
  const IsoMesh& m = problem.mesh;
  const double hx = m.hx_m(), hy = m.hy_m(), diag = std::hypot(hx, hy);
  problem.edges.clear();
  problem.smoothness.clear();
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      if (c + 1 < m.cols) problem.edges.push_back({m.index(c, r), m.index(c + 1, r), hx});
      if (r + 1 < m.rows) problem.edges.push_back({m.index(c, r), m.index(c, r + 1), hy});
      if (c + 1 < m.cols && r + 1 < m.rows) {
        // Both diagonals: shear is as stiff both ways, so a fold is not biased to one diagonal.
        problem.edges.push_back({m.index(c, r), m.index(c + 1, r + 1), diag, true});
        problem.edges.push_back({m.index(c + 1, r), m.index(c, r + 1), diag, true});
      }
    }
  }
  // Thin-plate energy x_uu^2 + 2 x_uv^2 + x_vv^2 by finite differences.
  const double kxx = bending_weight / (hx * hx), kyy = bending_weight / (hy * hy);
  const double kxy = bending_weight * std::sqrt(2.0) / (hx * hy);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      if (c >= 1 && c + 1 < m.cols) {
        problem.smoothness.push_back(
            {{m.index(c - 1, r), m.index(c, r), m.index(c + 1, r), 0}, {kxx, -2 * kxx, kxx, 0}, 3});
      }
      if (r >= 1 && r + 1 < m.rows) {
        problem.smoothness.push_back(
            {{m.index(c, r - 1), m.index(c, r), m.index(c, r + 1), 0}, {kyy, -2 * kyy, kyy, 0}, 3});
      }
      if (c + 1 < m.cols && r + 1 < m.rows) {
        problem.smoothness.push_back(
            {{m.index(c, r), m.index(c + 1, r), m.index(c, r + 1), m.index(c + 1, r + 1)},
             {kxy, -kxy, -kxy, kxy},
             4});
      }
    }
  }
  if (curvature_change_weight <= 0) return;
  // Third differences: a hidden region continues the curvature it is seen to have (a cylinder goes
  // on bending) instead of going straight on.
  const double cx = curvature_change_weight / (hx * hx * hx);
  const double cy = curvature_change_weight / (hy * hy * hy);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) {
      if (c >= 1 && c + 2 < m.cols) {
        problem.smoothness.push_back(
            {{m.index(c - 1, r), m.index(c, r), m.index(c + 1, r), m.index(c + 2, r)},
             {-cx, 3 * cx, -3 * cx, cx},
             4});
      }
      if (r >= 1 && r + 2 < m.rows) {
        problem.smoothness.push_back(
            {{m.index(c, r - 1), m.index(c, r), m.index(c, r + 1), m.index(c, r + 2)},
             {-cy, 3 * cy, -3 * cy, cy},
             4});
      }
    }
  }
}

void set_smoothness_reference(IsoProblem& problem, const std::vector<Eigen::Vector3d>& x,
                              const std::vector<double>& node_fraction) {
  problem.smoothness_reference.clear();
  if (std::all_of(node_fraction.begin(), node_fraction.end(), [](double f) { return f == 0.0; }))
    return;
  for (const LinearTerm& t : problem.smoothness) {
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    double fraction = 1.0;
    for (int k = 0; k < t.count; ++k) {
      r += t.coefficient[k] * x[t.node[k]];
      fraction = std::min(fraction, node_fraction[t.node[k]]);
    }
    problem.smoothness_reference.push_back(fraction * r);
  }
}

namespace {
/// Twice the cost of the rays, the points and the edges: what both costs below hold. A ray whose
/// dot lies behind its camera adds behind_camera_cost.
double data_terms(const IsoProblem& p, const std::vector<Eigen::Vector3d>& x,
                  double behind_camera_cost) {
  double cost = 0.0;
  for (const RayTerm& t : p.rays) {
    const Eigen::Vector3d v = geometry::interpolate(t.at, x) - t.origin_m;
    const double s = t.direction.dot(v);
    if (!(s > kMinRayDepthM)) {
      cost += behind_camera_cost;
      continue;
    }
    const double r1 = t.focal_px * t.u1.dot(v) / s, r2 = t.focal_px * t.u2.dot(v) / s;
    cost += huber_rho(r1 * r1 + r2 * r2, p.huber);
  }
  for (const PointTerm& t : p.points) {
    cost += huber_rho(
        (p.point_weight * (geometry::interpolate(t.at, x) - t.target_m)).squaredNorm(), p.huber);
  }
  for (const EdgeTerm& e : p.edges) {
    const double r = p.edge_weight(e) * ((x[e.a] - x[e.b]).norm() - e.length_m);
    cost += r * r;
  }
  return cost;
}
}  // namespace

double data_cost(const IsoProblem& p, const std::vector<Eigen::Vector3d>& x) {
  return 0.5 * data_terms(p, x, 2.0 * p.huber * 1e4);  // behind the camera: as bad as 10^4 px
}

double total_cost(const IsoProblem& p, const std::vector<Eigen::Vector3d>& x) {
  // A ray whose dot lies behind its camera is left out.
  double cost = data_terms(p, x, 0.0);
  for (std::size_t i = 0; i < p.smoothness.size(); ++i)
    cost += smoothness_residual(p, i, x).squaredNorm();
  if (p.prior_m.size() == x.size() && p.prior_weight.size() == x.size()) {
    for (std::size_t i = 0; i < x.size(); ++i)
      cost += p.prior_weight[i] * p.prior_weight[i] * (x[i] - p.prior_m[i]).squaredNorm();
  }
  if (p.table) {
    for (const Eigen::Vector3d& node : x)
      cost += std::pow(table_residual(p, node), 2);
  }
  return 0.5 * cost;
}

}  // namespace papertrack::models::detail
