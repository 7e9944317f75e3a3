#pragma once
// The rigid transform every library passes around: a_T_b maps points of frame b to frame a
// (metres). Its own header so that code that needs poses, not cameras (models), includes only it.

#include <Eigen/Geometry>

namespace papertrack::geometry {

using Pose3 = Eigen::Isometry3d;

}  // namespace papertrack::geometry
