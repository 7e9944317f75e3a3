// The joint bundle adjustment: Ceres with automatic derivatives, the sheet poses eliminated by
// the Schur complement (each touches only the cameras that saw it).
#include "bundle_adjustment.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <memory>
#include <set>

namespace papertrack::calibration::detail {
namespace {

template <typename T>
void project(const T* k, const T* camera_T_ref, const T* ref_T_sheet, const T* point, T* pixel,
             bool* in_front) {
  T in_ref[3];
  ceres::AngleAxisRotatePoint(ref_T_sheet, point, in_ref);
  for (int i = 0; i < 3; ++i)
    in_ref[i] += ref_T_sheet[3 + i];
  T pc[3];
  ceres::AngleAxisRotatePoint(camera_T_ref, in_ref, pc);
  for (int i = 0; i < 3; ++i)
    pc[i] += camera_T_ref[3 + i];
  *in_front = pc[2] > T(0);
  const T x = pc[0] / pc[2], y = pc[1] / pc[2];
  const T r2 = x * x + y * y;
  const T radial = T(1) + r2 * (k[4] + r2 * (k[5] + r2 * k[8]));
  const T xd = x * radial + T(2) * k[6] * x * y + k[7] * (r2 + T(2) * x * x);
  const T yd = y * radial + k[6] * (r2 + T(2) * y * y) + T(2) * k[7] * x * y;
  pixel[0] = k[0] * xd + k[2];
  pixel[1] = k[1] * yd + k[3];
}

struct DotResidual {
  Eigen::Vector3d point;
  Eigen::Vector2d pixel;

  template <typename T>
  bool operator()(const T* k, const T* camera_T_ref, const T* ref_T_sheet, T* residual) const {
    const T p[3] = {T(point.x()), T(point.y()), T(point.z())};
    T uv[2];
    bool in_front = false;
    project(k, camera_T_ref, ref_T_sheet, p, uv, &in_front);
    if (!in_front) return false;
    residual[0] = uv[0] - pixel.x();
    residual[1] = uv[1] - pixel.y();
    return true;
  }
};

}  // namespace

Eigen::Vector2d project_dot(const IntrinsicBlock& intrinsics, const PoseBlock& camera_T_ref,
                            const PoseBlock& ref_T_sheet, const Eigen::Vector3d& point_sheet_m) {
  double uv[2];
  bool in_front = false;
  project(intrinsics.data(), camera_T_ref.data(), ref_T_sheet.data(), point_sheet_m.data(), uv,
          &in_front);
  return {uv[0], uv[1]};
}

BaSummary run_bundle_adjustment(const std::vector<BaDot>& dots, BaState& state,
                                const BaOptions& options) {
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  std::unique_ptr<ceres::LossFunction> loss;
  if (options.huber_px > 0) loss = std::make_unique<ceres::HuberLoss>(options.huber_px);

  std::set<std::size_t> cameras, frames;
  for (const BaDot& dot : dots) {
    auto* cost = new ceres::AutoDiffCostFunction<DotResidual, 2, 9, 6, 6>(
        new DotResidual{dot.point_sheet_m, dot.pixel_px});
    problem.AddResidualBlock(cost, loss.get(), state.intrinsics[dot.camera].data(),
                             state.camera_T_ref[dot.camera].data(),
                             state.ref_T_sheet[dot.frame].data());
    cameras.insert(dot.camera);
    frames.insert(dot.frame);
  }
  BaSummary summary;
  if (dots.empty()) {
    summary.message = "no dots";
    return summary;
  }

  std::vector<int> fixed_terms;
  const FixedDistortion& fd = options.fixed_distortion;
  if (fd.k1) fixed_terms.push_back(4);
  if (fd.k2) fixed_terms.push_back(5);
  if (fd.p1) fixed_terms.push_back(6);
  if (fd.p2) fixed_terms.push_back(7);
  if (fd.k3) fixed_terms.push_back(8);
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (std::size_t c : cameras) {
    double* k = state.intrinsics[c].data();
    if (options.fix_intrinsics) {
      problem.SetParameterBlockConstant(k);
    } else if (!fixed_terms.empty()) {
      problem.SetManifold(k, new ceres::SubsetManifold(9, fixed_terms));
    }
    if (c == options.reference_camera)
      problem.SetParameterBlockConstant(state.camera_T_ref[c].data());
    ordering->AddElementToGroup(k, 1);
    ordering->AddElementToGroup(state.camera_T_ref[c].data(), 1);
  }
  for (std::size_t f : frames)
    ordering->AddElementToGroup(state.ref_T_sheet[f].data(), 0);

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.linear_solver_ordering = ordering;
  solver_options.max_num_iterations = options.max_iterations;
  // Tight enough for exact data to come back to 1e-6 (parameters to ~1e-10 relative), loose
  // enough that data which cannot fit exactly (noise, a bent sheet) stops within tens of steps.
  solver_options.function_tolerance = 1e-12;
  solver_options.gradient_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-10;
  solver_options.num_threads = 2;
  ceres::Solver::Summary solver_summary;
  ceres::Solve(solver_options, &problem, &solver_summary);
  summary.iterations = static_cast<int>(solver_summary.iterations.size());
  summary.usable = solver_summary.IsSolutionUsable();
  summary.message = solver_summary.BriefReport();
  if (!summary.usable || !options.covariance) return summary;

  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::SPARSE_QR;
  covariance_options.num_threads = 2;
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (std::size_t c : cameras) {
    if (!options.fix_intrinsics)
      blocks.emplace_back(state.intrinsics[c].data(), state.intrinsics[c].data());
    if (c != options.reference_camera)
      blocks.emplace_back(state.camera_T_ref[c].data(), state.camera_T_ref[c].data());
  }
  if (!covariance.Compute(blocks, &problem)) return summary;
  BaCovariance result;
  result.intrinsics.assign(state.intrinsics.size(), Eigen::Matrix<double, 9, 9>::Zero());
  result.camera_T_ref.assign(state.intrinsics.size(), Eigen::Matrix<double, 6, 6>::Zero());
  for (std::size_t c : cameras) {
    if (!options.fix_intrinsics) {
      Eigen::Matrix<double, 9, 9, Eigen::RowMajor> m;
      covariance.GetCovarianceBlock(state.intrinsics[c].data(), state.intrinsics[c].data(),
                                    m.data());
      result.intrinsics[c] = m;
    }
    if (c != options.reference_camera) {
      Eigen::Matrix<double, 6, 6, Eigen::RowMajor> m;
      covariance.GetCovarianceBlock(state.camera_T_ref[c].data(), state.camera_T_ref[c].data(),
                                    m.data());
      result.camera_T_ref[c] = m;
    }
  }
  summary.covariance = std::move(result);
  return summary;
}

}  // namespace papertrack::calibration::detail
