// The one translation unit that includes Ceres (it is slow to compile): pose refinement with
// automatic derivatives and ceres::HuberLoss, the reference the hand-written solver is measured
// against (docs/estimation.md).

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>

#include "internal.hpp"

namespace papertrack::estimation::detail {
namespace {

// Residual of one dot: pixel of exp(d_theta) q + t, with q = R0 * model point fixed.
struct DotReprojection {
  DotReprojection(const CameraModel& camera, const Eigen::Vector3d& q, const Eigen::Vector2d& px)
      : cam(camera), rotated_model(q), pixel(px) {}

  template <typename T>
  bool operator()(const T* d_theta, const T* translation, T* residual) const {
    const T q[3] = {T(rotated_model.x()), T(rotated_model.y()), T(rotated_model.z())};
    T w[3];
    ceres::AngleAxisRotatePoint(d_theta, q, w);
    for (int i = 0; i < 3; ++i)
      w[i] += translation[i];
    T c[3];
    for (int i = 0; i < 3; ++i) {
      c[i] = T(cam.R_cw(i, 0)) * w[0] + T(cam.R_cw(i, 1)) * w[1] + T(cam.R_cw(i, 2)) * w[2] +
             T(cam.t_cw(i));
    }
    if (!(c[2] > T(0))) return false;
    const T x = c[0] / c[2], y = c[1] / c[2];
    const T r2 = x * x + y * y;
    const T radial = T(1) + r2 * (T(cam.k1) + r2 * (T(cam.k2) + r2 * T(cam.k3)));
    const T xd = x * radial + T(2 * cam.p1) * x * y + T(cam.p2) * (r2 + T(2) * x * x);
    const T yd = y * radial + T(cam.p1) * (r2 + T(2) * y * y) + T(2 * cam.p2) * x * y;
    residual[0] = T(cam.fx) * xd + T(cam.skew) * yd + T(cam.cx) - T(pixel.x());
    residual[1] = T(cam.fy) * yd + T(cam.cy) - T(pixel.y());
    return true;
  }

  const CameraModel& cam;
  Eigen::Vector3d rotated_model;
  Eigen::Vector2d pixel;
};

}  // namespace

geometry::Pose3 refine_pose_ceres(std::span<const ViewTerms> views, const geometry::Pose3& initial,
                                  const RefineOptions& options) {
  double d_theta[3] = {0, 0, 0};
  double translation[3] = {initial.translation().x(), initial.translation().y(),
                           initial.translation().z()};
  // The loss outlives the problem, which does not own it (one loss for every residual).
  ceres::HuberLoss huber(options.huber_px > 0 ? options.huber_px : 1.0);
  ceres::LossFunction* loss = options.huber_px > 0 ? &huber : nullptr;
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  int residuals = 0;
  for (const ViewTerms& view : views) {
    for (std::size_t i = 0; i < view.model_m.size(); ++i) {
      auto* cost = new ceres::AutoDiffCostFunction<DotReprojection, 2, 3, 3>(
          new DotReprojection(*view.camera, initial.linear() * view.model_m[i], view.pixel_px[i]));
      problem.AddResidualBlock(cost, loss, d_theta, translation);
      ++residuals;
    }
  }
  if (residuals == 0) return initial;
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  // Converge as far as our own solver does (steps of ~1e-9), for a like-for-like comparison.
  solver_options.function_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-10;
  solver_options.gradient_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  if (!summary.IsSolutionUsable()) return initial;
  geometry::Pose3 pose = geometry::Pose3::Identity();
  const Eigen::Vector3d d(d_theta[0], d_theta[1], d_theta[2]);
  const double angle = d.norm();
  pose.linear() = angle > 0
                      ? Eigen::Matrix3d(Eigen::AngleAxisd(angle, d / angle).toRotationMatrix() *
                                        initial.linear())
                      : initial.linear();
  pose.translation() = Eigen::Vector3d(translation[0], translation[1], translation[2]);
  if (!pose.matrix().allFinite()) return initial;
  return pose;
}

}  // namespace papertrack::estimation::detail
