#pragma once
// Absolute orientation: the rigid motion that best maps one point set onto another (the paper's
// reference [24]; Kabsch / Umeyama without scale).

#include <Eigen/Core>
#include <optional>
#include <span>

#include "papertrack/geometry/camera.hpp"

namespace papertrack::estimation {

/// The rotation and translation T minimising sum_i |T from_i - to_i|^2, a proper rotation
/// (det +1) even for planar sets. Nothing when the sizes differ, there are fewer than three
/// pairs, or `from` is (nearly) collinear, so that a rotation about its line is free.
std::optional<geometry::Pose3> fit_rigid_transform(std::span<const Eigen::Vector3d> from,
                                                   std::span<const Eigen::Vector3d> to);

}  // namespace papertrack::estimation
