#pragma once
// Internal building blocks shared by the single-view, multi-view and benchmark paths, on
// precomputed data (undistorted points, camera models) so that the estimator's inner loops do no
// redundant work.

#include <Eigen/Core>
#include <optional>
#include <span>

#include "papertrack/estimation/planar_pose.hpp"
#include "papertrack/estimation/triangulation.hpp"
#include "projection.hpp"

namespace papertrack::estimation::detail {

/// The dots of one marker in one view, for pose refinement.
struct ViewTerms {
  const CameraModel* camera = nullptr;
  std::span<const Eigen::Vector3d> model_m;   // marker frame
  std::span<const Eigen::Vector2d> pixel_px;  // same length
};

/// A marker's pose from one view: the dot checks of `options`, the closed form, refinement (the
/// better candidate kept) and the residual check. `paper_mm` are the dots' paper positions.
ViewPose single_view_pose(std::span<const Eigen::Vector3d> model_m,
                          std::span<const Eigen::Vector2d> paper_mm,
                          std::span<const Eigen::Vector2d> normalised,
                          std::span<const Eigen::Vector2d> pixel_px, const CameraModel& camera,
                          const PlanarPoseOptions& options);

/// Refines world_T_marker on the reprojection error of all views (robust per options). Returns
/// the initial pose when it cannot improve it (e.g. a point behind a camera at the start).
geometry::Pose3 refine_pose(std::span<const ViewTerms> views, const geometry::Pose3& initial,
                            const RefineOptions& options);
geometry::Pose3 refine_pose_gauss_newton(std::span<const ViewTerms> views,
                                         const geometry::Pose3& initial,
                                         const RefineOptions& options);
geometry::Pose3 refine_pose_ceres(std::span<const ViewTerms> views, const geometry::Pose3& initial,
                                  const RefineOptions& options);

/// The robust cost the refinement minimises: sum over dots of Huber(|r|^2) (|r|^2 when
/// huber_px <= 0); +infinity when a point is behind a camera.
double robust_cost(std::span<const ViewTerms> views, const geometry::Pose3& world_T_marker,
                   double huber_px);

/// Sum of squared reprojection errors (px^2) of one view; points behind the camera count as
/// +infinity.
double view_squared_error(const ViewTerms& view, const geometry::Pose3& world_T_marker);

/// One view of a point to triangulate.
struct RayView {
  const CameraModel* camera = nullptr;
  Eigen::Vector2d normalised = Eigen::Vector2d::Zero();  // undistorted (X/Z, Y/Z)
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();
};

/// Linear triangulation (triangulation.hpp), then refine_iterations Gauss-Newton steps.
/// Nothing when the rays are too close to parallel or the point is behind a camera.
std::optional<Eigen::Vector3d> triangulate_rays(std::span<const RayView> views,
                                                const TriangulationOptions& options);

/// RMS reprojection error of a world point over its views, px.
double point_rms_px(std::span<const RayView> views, const Eigen::Vector3d& world_m);

}  // namespace papertrack::estimation::detail
