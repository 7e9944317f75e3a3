#pragma once
// Library papertrack::dds_values: the IDL's shared value types (idl/papertrack_common.idl and the
// robot's QuatPose) and Eigen's / markers' equivalents, for every per-topic conversion piece.

#include <Eigen/Geometry>

#include "papertrack/dds/topics.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace papertrack::dds {

papertrack_msg_Pose to_msg(const Eigen::Isometry3d& pose);
Eigen::Isometry3d from_msg(const papertrack_msg_Pose& pose);

/// The rotation as a unit quaternion (w >= 0: of q and -q, the one a reader can compare).
papertrack_msg_QuatPose to_quat_msg(const Eigen::Isometry3d& pose);
/// Converts whatever it is given (a non-unit quaternion is normalised by Eigen's rotation):
/// check with is_unit_quaternion() first.
Eigen::Isometry3d from_msg(const papertrack_msg_QuatPose& pose);
/// Every number finite and the quaternion of unit norm within `tolerance`.
bool is_finite(const papertrack_msg_QuatPose& pose);
bool is_unit_quaternion(const papertrack_msg_QuatPose& pose, double tolerance = 1e-6);

papertrack_msg_Vec3 to_msg(const Eigen::Vector3d& v);
Eigen::Vector3d from_msg(const papertrack_msg_Vec3& v);

papertrack_msg_Face to_msg(markers::Face face);
markers::Face from_msg(papertrack_msg_Face face);

}  // namespace papertrack::dds
