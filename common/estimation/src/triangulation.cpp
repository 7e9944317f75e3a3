#include "papertrack/estimation/triangulation.hpp"

#include <cmath>
#include <vector>

#include "internal.hpp"

namespace papertrack::estimation {
namespace detail {
namespace {

// Solves the symmetric 3 x 3 system by its adjugate; false when it is (nearly) singular relative
// to its scale. Much cheaper than a general factorisation at this size.
bool solve_symmetric3(const Eigen::Matrix3d& m, const Eigen::Vector3d& b, Eigen::Vector3d& x) {
  const double c00 = m(1, 1) * m(2, 2) - m(1, 2) * m(1, 2);
  const double c01 = m(0, 2) * m(1, 2) - m(0, 1) * m(2, 2);
  const double c02 = m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1);
  const double c11 = m(0, 0) * m(2, 2) - m(0, 2) * m(0, 2);
  const double c12 = m(0, 1) * m(0, 2) - m(0, 0) * m(1, 2);
  const double c22 = m(0, 0) * m(1, 1) - m(0, 1) * m(0, 1);
  const double det = m(0, 0) * c00 + m(0, 1) * c01 + m(0, 2) * c02;
  const double scale = m.trace() / 3;
  if (!(std::abs(det) > 1e-14 * scale * scale * scale)) return false;
  x = Eigen::Vector3d(c00 * b.x() + c01 * b.y() + c02 * b.z(),
                      c01 * b.x() + c11 * b.y() + c12 * b.z(),
                      c02 * b.x() + c12 * b.y() + c22 * b.z()) /
      det;
  return x.allFinite();
}

// Reprojection cost of a point and its Gauss-Newton normal equations; false if it is behind a
// camera.
bool linearise_point(std::span<const RayView> views, const Eigen::Vector3d& point, double& cost,
                     Eigen::Matrix3d& jtj, Eigen::Vector3d& jtr) {
  cost = 0;
  jtj.setZero();
  jtr.setZero();
  for (const RayView& v : views) {
    const Eigen::Vector3d pc = v.camera->to_camera(point);
    if (!(pc.z() > 0)) return false;
    Eigen::Matrix<double, 2, 3> jp;
    const Eigen::Vector2d residual = v.camera->project_camera(pc, &jp) - v.pixel_px;
    const Eigen::Matrix<double, 2, 3> j = jp * v.camera->R_cw;
    cost += residual.squaredNorm();
    jtj.noalias() += j.transpose() * j;
    jtr.noalias() += j.transpose() * residual;
  }
  return std::isfinite(cost);
}

}  // namespace

std::optional<Eigen::Vector3d> triangulate_rays(std::span<const RayView> views,
                                                const TriangulationOptions& options) {
  if (views.size() < 2) return std::nullopt;
  // Widest pair of rays: below the minimum angle the depth is not determined.
  const double min_sin = std::sin(options.min_ray_angle_rad);
  bool wide_enough = false;
  for (std::size_t i = 0; i < views.size() && !wide_enough; ++i) {
    const Eigen::Vector3d di =
        views[i].camera->R_cw.transpose() * views[i].normalised.homogeneous();
    for (std::size_t j = i + 1; j < views.size(); ++j) {
      const Eigen::Vector3d dj =
          views[j].camera->R_cw.transpose() * views[j].normalised.homogeneous();
      if (di.cross(dj).squaredNorm() >= min_sin * min_sin * di.squaredNorm() * dj.squaredNorm()) {
        wide_enough = true;
        break;
      }
    }
  }
  if (!wide_enough) return std::nullopt;

  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const RayView& v : views) {
    const Eigen::Matrix3d& r = v.camera->R_cw;
    const Eigen::Vector3d& t = v.camera->t_cw;
    const Eigen::Vector3d a1 = v.normalised.x() * r.row(2).transpose() - r.row(0).transpose();
    const Eigen::Vector3d a2 = v.normalised.y() * r.row(2).transpose() - r.row(1).transpose();
    const double b1 = t.x() - v.normalised.x() * t.z(), b2 = t.y() - v.normalised.y() * t.z();
    normal.noalias() += a1 * a1.transpose() + a2 * a2.transpose();
    rhs += b1 * a1 + b2 * a2;
  }
  Eigen::Vector3d point;
  if (!solve_symmetric3(normal, rhs, point)) return std::nullopt;

  // Gauss-Newton on the reprojection error; a step that does not lower it ends the refinement.
  double cost = 0;
  Eigen::Matrix3d jtj;
  Eigen::Vector3d jtr;
  if (!linearise_point(views, point, cost, jtj, jtr)) return std::nullopt;
  for (int iteration = 0; iteration < options.refine_iterations; ++iteration) {
    Eigen::Vector3d step;
    if (!solve_symmetric3(jtj, -jtr, step)) break;
    const Eigen::Vector3d candidate = point + step;
    // The cost alone decides; the Jacobian is only formed where another step follows.
    double next_cost = 0;
    for (const RayView& v : views) {
      const Eigen::Vector3d pc = v.camera->to_camera(candidate);
      next_cost = pc.z() > 0 ? next_cost + (v.camera->project_camera(pc) - v.pixel_px).squaredNorm()
                             : std::numeric_limits<double>::infinity();
    }
    if (!(next_cost <= cost)) break;
    point = candidate;
    cost = next_cost;
    if (step.squaredNorm() < 1e-12) break;  // under a micrometre: converged
    if (iteration + 1 == options.refine_iterations) break;
    if (!linearise_point(views, point, cost, jtj, jtr)) break;
  }
  return point;
}

double point_rms_px(std::span<const RayView> views, const Eigen::Vector3d& world_m) {
  if (views.empty()) return 0.0;
  double sum = 0;
  for (const RayView& v : views) {
    const Eigen::Vector3d pc = v.camera->to_camera(world_m);
    if (!(pc.z() > 0)) return std::numeric_limits<double>::infinity();
    sum += (v.camera->project_camera(pc) - v.pixel_px).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(views.size()));
}

}  // namespace detail

std::optional<TriangulatedPoint> triangulate(const std::vector<geometry::PinholeCamera>& cameras,
                                             std::span<const CameraPixel> views,
                                             const TriangulationOptions& options) {
  if (views.size() < 2) return std::nullopt;
  std::vector<detail::CameraModel> models;
  std::vector<detail::RayView> rays;
  models.reserve(views.size());
  rays.reserve(views.size());
  for (const CameraPixel& view : views) {
    if (view.camera_index >= cameras.size() || !view.pixel_px.allFinite()) return std::nullopt;
    const geometry::PinholeCamera& camera = cameras[view.camera_index];
    models.push_back(detail::CameraModel::of(camera));
    rays.push_back({nullptr, camera.undistort(view.pixel_px), view.pixel_px});
  }
  for (std::size_t i = 0; i < rays.size(); ++i)
    rays[i].camera = &models[i];
  const std::optional<Eigen::Vector3d> point = detail::triangulate_rays(rays, options);
  if (!point) return std::nullopt;
  TriangulatedPoint out;
  out.world_m = *point;
  out.rms_px = detail::point_rms_px(rays, *point);
  out.views = static_cast<int>(rays.size());
  return out;
}

}  // namespace papertrack::estimation
