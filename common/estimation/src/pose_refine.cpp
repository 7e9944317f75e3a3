// Levenberg-Marquardt on the six parameters of world_T_marker, with the Huber loss applied by
// reweighting (IRLS). Written out by hand because for one marker (a dozen dots in two or three
// views) the setup cost of a general solver is larger than the solve (docs/estimation.md).

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "internal.hpp"

namespace papertrack::estimation::detail {
namespace {

// rho(s) / 2 of the Huber loss on the squared error s, and its derivative (the IRLS weight).
struct Huber {
  double delta = 0;  // <= 0: plain least squares
  double cost(double s) const {
    if (delta <= 0 || s <= delta * delta) return s;
    return 2 * delta * std::sqrt(s) - delta * delta;
  }
  double weight(double s) const {
    if (delta <= 0 || s <= delta * delta) return 1.0;
    return delta / std::sqrt(s);
  }
};

struct Linearisation {
  Eigen::Matrix<double, 6, 6> jtj;  // upper triangle only
  Eigen::Matrix<double, 6, 1> jtr;
  double cost = 0;  // sum of rho
};

// Robust cost at the pose and its weighted normal equations in the local parameters
// (d_theta, d_t): R <- exp(d_theta) R, t <- t + d_t. A row a of d pixel / d world point gives
// the Jacobian row [q x a, a] with q = R * model point (a . (d_theta x q) = d_theta . (q x a)).
// Written out in scalars: Eigen's small fixed-size products cost several times more here.
// False if a point is behind a camera.
bool linearise(std::span<const ViewTerms> views, const geometry::Pose3& pose, const Huber& loss,
               Linearisation& out) {
  double h[6][6] = {};
  double g[6] = {};
  double cost = 0;
  const Eigen::Matrix3d& r = pose.linear();
  const Eigen::Vector3d& t = pose.translation();
  for (const ViewTerms& view : views) {
    const CameraModel& cam = *view.camera;
    const Eigen::Matrix3d& rc = cam.R_cw;
    for (std::size_t i = 0; i < view.model_m.size(); ++i) {
      const Eigen::Vector3d q = r * view.model_m[i];
      const Eigen::Vector3d pc = rc * (q + t) + cam.t_cw;
      if (!(pc.z() > 0)) return false;
      Eigen::Matrix<double, 2, 3> jp;
      const Eigen::Vector2d e = cam.project_camera(pc, &jp) - view.pixel_px[i];
      const double s = e.squaredNorm();
      const double w = loss.weight(s);
      cost += loss.cost(s);
      double j[2][6];
      for (int row = 0; row < 2; ++row) {
        // a = jp.row(row) * R_cw: d pixel / d world point.
        const double a0 = jp(row, 0) * rc(0, 0) + jp(row, 1) * rc(1, 0) + jp(row, 2) * rc(2, 0);
        const double a1 = jp(row, 0) * rc(0, 1) + jp(row, 1) * rc(1, 1) + jp(row, 2) * rc(2, 1);
        const double a2 = jp(row, 0) * rc(0, 2) + jp(row, 1) * rc(1, 2) + jp(row, 2) * rc(2, 2);
        j[row][0] = q.y() * a2 - q.z() * a1;
        j[row][1] = q.z() * a0 - q.x() * a2;
        j[row][2] = q.x() * a1 - q.y() * a0;
        j[row][3] = a0;
        j[row][4] = a1;
        j[row][5] = a2;
      }
      for (int m = 0; m < 6; ++m) {
        const double w0 = w * j[0][m], w1 = w * j[1][m];
        for (int n = m; n < 6; ++n)
          h[m][n] += w0 * j[0][n] + w1 * j[1][n];
        g[m] += w0 * e.x() + w1 * e.y();
      }
    }
  }
  for (int m = 0; m < 6; ++m) {
    for (int n = m; n < 6; ++n)
      out.jtj(m, n) = h[m][n];
    out.jtr(m) = g[m];
  }
  out.cost = cost;
  return std::isfinite(cost);
}

geometry::Pose3 apply_step(const geometry::Pose3& pose, const Eigen::Matrix<double, 6, 1>& step) {
  geometry::Pose3 next = pose;
  const Eigen::Vector3d d_theta = step.head<3>();
  const double angle = d_theta.norm();
  if (angle > 0) {
    next.linear() = Eigen::AngleAxisd(angle, d_theta / angle).toRotationMatrix() * pose.linear();
  }
  next.translation() += step.tail<3>();
  return next;
}

}  // namespace

geometry::Pose3 refine_pose_gauss_newton(std::span<const ViewTerms> views,
                                         const geometry::Pose3& initial,
                                         const RefineOptions& options) {
  const Huber loss{options.huber_px};
  double radius_m = 0;  // of the model: how far a rotation step moves a dot
  for (const ViewTerms& view : views) {
    for (const Eigen::Vector3d& m : view.model_m)
      radius_m = std::max(radius_m, m.norm());
  }
  geometry::Pose3 pose = initial;
  Linearisation current;
  if (!linearise(views, pose, loss, current)) return initial;
  double lambda = 1e-6;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    Eigen::Matrix<double, 6, 6> damped = current.jtj;
    damped.diagonal() *= 1 + lambda;
    const Eigen::Matrix<double, 6, 1> step =
        -damped.selfadjointView<Eigen::Upper>().ldlt().solve(current.jtr);
    if (!step.allFinite()) break;
    // Below nanometres (1e-5 px at 1 m) the cost no longer resolves the step.
    if (step.head<3>().norm() < 1e-8 && step.tail<3>().norm() < 1e-8) break;
    const geometry::Pose3 candidate = apply_step(pose, step);
    // The cost alone decides; the Jacobian is only formed where another step follows.
    if (robust_cost(views, candidate, options.huber_px) <= current.cost) {
      pose = candidate;
      lambda = std::max(lambda / 10, 1e-9);
      // Converged once a step moves no dot by more than 5 um (0.006 px at 1 m): the steps shrink
      // by ~30-100x each (measured), so what is left is nanometres.
      if (step.head<3>().norm() * radius_m + step.tail<3>().norm() < 5e-6) break;
      if (iteration + 1 == options.max_iterations) break;
      if (!linearise(views, pose, loss, current)) break;
    } else {
      lambda *= 10;
      if (lambda > 1e6) break;
    }
  }
  return pose;
}

double robust_cost(std::span<const ViewTerms> views, const geometry::Pose3& world_T_marker,
                   double huber_px) {
  const Huber loss{huber_px};
  double cost = 0;
  for (const ViewTerms& view : views) {
    for (std::size_t i = 0; i < view.model_m.size(); ++i) {
      const Eigen::Vector3d pc = view.camera->to_camera(world_T_marker * view.model_m[i]);
      if (!(pc.z() > 0)) return std::numeric_limits<double>::infinity();
      cost += loss.cost((view.camera->project_camera(pc) - view.pixel_px[i]).squaredNorm());
    }
  }
  return cost;
}

geometry::Pose3 refine_pose(std::span<const ViewTerms> views, const geometry::Pose3& initial,
                            const RefineOptions& options) {
  switch (options.method) {
    case RefineMethod::kNone:
      return initial;
    case RefineMethod::kGaussNewton:
      return refine_pose_gauss_newton(views, initial, options);
    case RefineMethod::kCeres:
      return refine_pose_ceres(views, initial, options);
  }
  return initial;
}

}  // namespace papertrack::estimation::detail
