#include "papertrack/estimation/planar_pose.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "internal.hpp"

namespace papertrack::estimation {
namespace {

// Hartley's normalisation: centroid to the origin, mean distance sqrt(2).
Eigen::Matrix3d normalising_transform(std::span<const Eigen::Vector2d> points) {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points)
    centroid += p;
  centroid /= static_cast<double>(points.size());
  double mean_distance = 0;
  for (const Eigen::Vector2d& p : points)
    mean_distance += (p - centroid).norm();
  mean_distance /= static_cast<double>(points.size());
  const double s = mean_distance > 0 ? std::sqrt(2.0) / mean_distance : 1.0;
  Eigen::Matrix3d t;
  t << s, 0, -s * centroid.x(), 0, s, -s * centroid.y(), 0, 0, 1;
  return t;
}

}  // namespace

std::string_view to_string(RefineMethod method) {
  switch (method) {
    case RefineMethod::kNone:
      return "none";
    case RefineMethod::kGaussNewton:
      return "gauss-newton";
    case RefineMethod::kCeres:
      return "ceres";
  }
  return "?";
}

std::string_view to_string(ClosedForm closed_form) {
  switch (closed_form) {
    case ClosedForm::kPlanarJacobian:
      return "planar-jacobian";
    case ClosedForm::kHomographyColumns:
      return "homography-columns";
  }
  return "?";
}

std::string_view to_string(PoseStatus status) {
  switch (status) {
    case PoseStatus::kOk:
      return "ok";
    case PoseStatus::kTooFewDots:
      return "too few dots";
    case PoseStatus::kCollinearDots:
      return "collinear dots";
    case PoseStatus::kDegenerate:
      return "degenerate";
    case PoseStatus::kPoorFit:
      return "poor fit";
  }
  return "?";
}

std::optional<Eigen::Matrix3d> fit_homography(std::span<const Eigen::Vector2d> plane,
                                              std::span<const Eigen::Vector2d> image) {
  if (plane.size() != image.size() || plane.size() < 4) return std::nullopt;
  const Eigen::Matrix3d tp = normalising_transform(plane);
  const Eigen::Matrix3d ti = normalising_transform(image);
  // Normal equations of the 2n x 8 system with h33 = 1.
  Eigen::Matrix<double, 8, 8> ata = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 1> atb = Eigen::Matrix<double, 8, 1>::Zero();
  for (std::size_t i = 0; i < plane.size(); ++i) {
    const double x = tp(0, 0) * plane[i].x() + tp(0, 2), y = tp(1, 1) * plane[i].y() + tp(1, 2);
    const double u = ti(0, 0) * image[i].x() + ti(0, 2), v = ti(1, 1) * image[i].y() + ti(1, 2);
    Eigen::Matrix<double, 8, 1> a, b;
    a << x, y, 1, 0, 0, 0, -u * x, -u * y;
    b << 0, 0, 0, x, y, 1, -v * x, -v * y;
    ata.selfadjointView<Eigen::Lower>().rankUpdate(a);
    ata.selfadjointView<Eigen::Lower>().rankUpdate(b);
    atb += u * a + v * b;
  }
  const Eigen::LDLT<Eigen::Matrix<double, 8, 8>, Eigen::Lower> ldlt(ata);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-13)) return std::nullopt;
  const Eigen::Matrix<double, 8, 1> h = ldlt.solve(atb);
  Eigen::Matrix3d hn;
  hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  Eigen::Matrix3d out = ti.inverse() * hn * tp;
  if (!out.allFinite()) return std::nullopt;
  return out;
}

std::optional<geometry::Pose3> pose_from_homography(const Eigen::Matrix3d& homography) {
  if (!homography.allFinite()) return std::nullopt;
  const Eigen::Vector3d h1 = homography.col(0), h2 = homography.col(1), h3 = homography.col(2);
  const double n1 = h1.norm(), n2 = h2.norm();
  if (!(n1 > 0) || !(n2 > 0)) return std::nullopt;
  // A plane seen edge-on (or a poor fit) gives columns of very different length or direction.
  if (std::min(n1, n2) < 1e-3 * std::max(n1, n2)) return std::nullopt;
  const double sign = h3.z() < 0 ? -1.0 : 1.0;  // the plane's origin in front of the camera
  const Eigen::Vector3d r1 = (sign / n1) * h1, r2 = (sign / n2) * h2;
  Eigen::Matrix3d r;
  r.col(0) = r1;
  r.col(1) = r2;
  r.col(2) = r1.cross(r2);
  if (!(r.col(2).norm() > 1e-6)) return std::nullopt;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d rotation = svd.matrixU() * svd.matrixV().transpose();
  if (rotation.determinant() < 0) return std::nullopt;  // r3 = r1 x r2 makes this impossible
  geometry::Pose3 pose = geometry::Pose3::Identity();
  pose.linear() = rotation;
  pose.translation() = (2.0 * sign / (n1 + n2)) * h3;
  if (!pose.matrix().allFinite() || !(pose.translation().z() > 0)) return std::nullopt;
  return pose;
}

std::optional<std::array<geometry::Pose3, 2>> poses_from_homography_jacobian(
    const Eigen::Matrix3d& homography, const Eigen::Vector2d& plane_point) {
  if (!homography.allFinite() || !plane_point.allFinite()) return std::nullopt;
  const Eigen::Vector3d image_h = homography * plane_point.homogeneous();
  const double w = image_h.z();
  if (!(std::abs(w) > 0)) return std::nullopt;
  const Eigen::Vector2d u0 = image_h.head<2>() / w;
  // Jacobian of x -> hnormalized(H (x, 1)) at the plane point.
  Eigen::Matrix2d jacobian;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      jacobian(i, j) = (homography(i, j) - u0(i) * homography(2, j)) / w;
    }
  }
  // Rv: the rotation taking the optical axis onto the ray p through u0 (about z x p).
  const Eigen::Vector3d ray = Eigen::Vector3d(u0.x(), u0.y(), 1.0).normalized();
  const Eigen::Matrix3d rv =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), ray).toRotationMatrix();
  // [I | -u0] Rv = [A | 0]: the projection's Jacobian in the rotated frame.
  Eigen::Matrix<double, 2, 3> project_jacobian;
  project_jacobian << 1, 0, -u0.x(), 0, 1, -u0.y();
  const Eigen::Matrix2d a = (project_jacobian * rv).leftCols<2>();
  if (!(std::abs(a.determinant()) > 1e-12)) return std::nullopt;
  const Eigen::Matrix2d b = a.inverse() * jacobian;
  // gamma = 1/z: the largest singular value of B; then b b^T = I - B^T B / gamma^2.
  const Eigen::Matrix2d btb = b.transpose() * b;
  const double half_trace = btb.trace() / 2;
  const double gamma_sq = half_trace + std::hypot((btb(0, 0) - btb(1, 1)) / 2, btb(0, 1));
  if (!(gamma_sq > 0) || !std::isfinite(gamma_sq)) return std::nullopt;
  const double gamma = std::sqrt(gamma_sq);
  const Eigen::Matrix2d rest = Eigen::Matrix2d::Identity() - btb / gamma_sq;
  Eigen::Vector2d third(std::sqrt(std::max(rest(0, 0), 0.0)), std::sqrt(std::max(rest(1, 1), 0.0)));
  if (rest(0, 1) < 0) third.y() = -third.y();
  const Eigen::Vector3d center_camera = Eigen::Vector3d(u0.x(), u0.y(), 1.0) / gamma;
  std::array<geometry::Pose3, 2> poses;
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector2d row = s == 0 ? third : Eigen::Vector2d(-third);
    Eigen::Matrix3d q;
    q.col(0) << b(0, 0) / gamma, b(1, 0) / gamma, row.x();
    q.col(1) << b(0, 1) / gamma, b(1, 1) / gamma, row.y();
    q.col(2) = q.col(0).cross(q.col(1));
    geometry::Pose3 pose = geometry::Pose3::Identity();
    // Q is orthonormal up to rounding; keep the rotation exact.
    pose.linear() = Eigen::Quaterniond(rv * q).normalized().toRotationMatrix();
    // The plane point sits at center_camera; the plane's origin is offset from it in the plane.
    pose.translation() =
        center_camera - pose.linear() * Eigen::Vector3d(plane_point.x(), plane_point.y(), 0);
    if (!pose.matrix().allFinite()) return std::nullopt;
    poses[s] = pose;
  }
  return poses;
}

bool supports_homography(std::span<const Eigen::Vector2d> points, double min_spread) {
  if (points.size() < 4) return false;
  if (line_fit_rms(points) < min_spread) return false;
  // All but one on a line: leave each point out in turn.
  std::array<Eigen::Vector2d, kMaxDotKeys> storage;
  std::vector<Eigen::Vector2d> heap;
  Eigen::Vector2d* rest = storage.data();
  if (points.size() - 1 > storage.size()) {
    heap.resize(points.size() - 1);
    rest = heap.data();
  }
  for (std::size_t skip = 0; skip < points.size(); ++skip) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (i != skip) rest[k++] = points[i];
    }
    // The RMS over n-1 points; a line through them all leaves at most min_spread on average.
    if (line_fit_rms(std::span<const Eigen::Vector2d>(rest, k)) < min_spread) return false;
  }
  return true;
}

double line_fit_rms(std::span<const Eigen::Vector2d> points) {
  if (points.size() < 2) return 0.0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points)
    mean += p;
  mean /= static_cast<double>(points.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d d = p - mean;
    sxx += d.x() * d.x(), sxy += d.x() * d.y(), syy += d.y() * d.y();
  }
  const double n = static_cast<double>(points.size());
  sxx /= n, sxy /= n, syy /= n;
  // Smaller eigenvalue of the 2 x 2 scatter: the mean squared distance from the best line.
  const double half_trace = (sxx + syy) / 2;
  const double smaller = half_trace - std::hypot((sxx - syy) / 2, sxy);
  return std::sqrt(std::max(smaller, 0.0));
}

namespace detail {

ViewPose single_view_pose(std::span<const Eigen::Vector3d> model_m,
                          std::span<const Eigen::Vector2d> paper_mm,
                          std::span<const Eigen::Vector2d> normalised,
                          std::span<const Eigen::Vector2d> pixel_px, const CameraModel& camera,
                          const PlanarPoseOptions& options) {
  ViewPose result;
  const std::size_t n = model_m.size();
  result.dot_count = static_cast<int>(n);
  if (n < static_cast<std::size_t>(std::max(options.min_dots, 4))) {
    result.status = PoseStatus::kTooFewDots;
    return result;
  }
  if (!supports_homography(paper_mm, options.min_dot_spread_mm)) {
    result.status = PoseStatus::kCollinearDots;
    return result;
  }
  std::array<Eigen::Vector2d, kMaxDotKeys> plane_storage;
  std::vector<Eigen::Vector2d> plane_heap;
  Eigen::Vector2d* plane = plane_storage.data();
  if (n > plane_storage.size()) {
    plane_heap.resize(n);
    plane = plane_heap.data();
  }
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    plane[i] = model_m[i].head<2>();
    centroid += plane[i];
  }
  centroid /= static_cast<double>(n);
  const std::optional<Eigen::Matrix3d> h =
      fit_homography(std::span<const Eigen::Vector2d>(plane, n), normalised);
  std::array<geometry::Pose3, 2> candidates;
  std::size_t candidate_count = 0;
  if (!h) {
    // no candidate
  } else if (options.closed_form == ClosedForm::kHomographyColumns) {
    if (const std::optional<geometry::Pose3> pose = pose_from_homography(*h)) {
      candidates[candidate_count++] = *pose;
    }
  } else if (const auto poses = poses_from_homography_jacobian(*h, centroid)) {
    candidates = *poses;
    candidate_count = 2;
  }
  geometry::Pose3 world_T_camera = geometry::Pose3::Identity();
  world_T_camera.linear() = camera.R_cw.transpose();
  world_T_camera.translation() = -(camera.R_cw.transpose() * camera.t_cw);
  const ViewTerms view{&camera, model_m, pixel_px};
  const std::span<const ViewTerms> views(&view, 1);
  double best_cost = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < candidate_count; ++c) {
    const geometry::Pose3 refined =
        refine_pose(views, world_T_camera * candidates[c], options.refine);
    const double cost = robust_cost(views, refined, options.refine.huber_px);
    if (cost < best_cost) {
      best_cost = cost;
      result.world_T_marker = refined;
    }
  }
  if (!std::isfinite(best_cost)) {
    result.status = PoseStatus::kDegenerate;
    return result;
  }
  result.residual_rms_px =
      std::sqrt(view_squared_error(view, result.world_T_marker) / static_cast<double>(n));
  result.status = result.residual_rms_px <= options.max_residual_rms_px ? PoseStatus::kOk
                                                                        : PoseStatus::kPoorFit;
  return result;
}

double view_squared_error(const ViewTerms& view, const geometry::Pose3& world_T_marker) {
  double sum = 0;
  for (std::size_t i = 0; i < view.model_m.size(); ++i) {
    const Eigen::Vector3d pc = view.camera->to_camera(world_T_marker * view.model_m[i]);
    if (!(pc.z() > 0)) return std::numeric_limits<double>::infinity();
    sum += (view.camera->project_camera(pc) - view.pixel_px[i]).squaredNorm();
  }
  return sum;
}

}  // namespace detail

ViewPose estimate_view_pose(const geometry::PinholeCamera& camera,
                            const MarkerObservation& observation,
                            const PlanarPoseOptions& options) {
  std::vector<Eigen::Vector3d> model;
  std::vector<Eigen::Vector2d> paper, pixels, normalised;
  for (const DotObservation& dot : observation.dots) {
    if (!dot.pixel_px.allFinite() || !dot.paper_mm.allFinite()) continue;
    model.push_back(marker_point_m(dot.paper_mm, observation.center_paper_mm));
    paper.push_back(dot.paper_mm);
    pixels.push_back(dot.pixel_px);
    normalised.push_back(camera.undistort(dot.pixel_px));
  }
  return detail::single_view_pose(model, paper, normalised, pixels, detail::CameraModel::of(camera),
                                  options);
}

}  // namespace papertrack::estimation
