#include "papertrack/robot/hand_geometry.hpp"

#include <algorithm>
#include <stdexcept>

namespace papertrack::robot {

HandGeometry HandGeometry::three_finger() {
  HandGeometry g;
  g.min_opening_m = 2.0 * g.fingertip_radius_m;
  g.fingertips = {{-1, 0.0}, {+1, -0.022}, {+1, +0.022}};
  return g;
}

HandGeometry HandGeometry::two_finger() {
  HandGeometry g;
  g.fingertip_radius_m = 0.008;
  g.min_opening_m = 2.0 * g.fingertip_radius_m;
  g.fingertips = {{-1, 0.0}, {+1, 0.0}};
  return g;
}

std::vector<Eigen::Vector3d> fingertips_in_wrist_m(const HandGeometry& geometry,
                                                   double finger_opening_m) {
  const double opening =
      std::clamp(finger_opening_m, geometry.min_opening_m, geometry.max_opening_m);
  std::vector<Eigen::Vector3d> tips;
  tips.reserve(geometry.fingertips.size());
  for (const FingertipPlacement& f : geometry.fingertips)
    tips.emplace_back(0.5 * opening * f.side, f.lateral_m, -geometry.finger_length_m);
  return tips;
}

std::vector<Eigen::Vector3d> fingertips_in_world_m(const HandGeometry& geometry,
                                                   const Eigen::Isometry3d& world_T_wrist,
                                                   double finger_opening_m) {
  std::vector<Eigen::Vector3d> tips = fingertips_in_wrist_m(geometry, finger_opening_m);
  for (Eigen::Vector3d& t : tips)
    t = world_T_wrist * t;
  return tips;
}

Eigen::Isometry3d wrist_for_fingertips(const HandGeometry& geometry,
                                       const Eigen::Vector3d& fingertip_centre_m,
                                       const Eigen::Vector3d& closing_dir,
                                       const Eigen::Vector3d& up) {
  if (up.norm() == 0.0) throw std::invalid_argument("wrist_for_fingertips: zero up vector");
  const Eigen::Vector3d z = up.normalized();
  const Eigen::Vector3d x_raw = closing_dir - closing_dir.dot(z) * z;
  if (x_raw.norm() < 1e-9)
    throw std::invalid_argument("wrist_for_fingertips: closing direction parallel to up");
  const Eigen::Vector3d x = x_raw.normalized();
  Eigen::Isometry3d world_T_wrist = Eigen::Isometry3d::Identity();
  world_T_wrist.linear().col(0) = x;
  world_T_wrist.linear().col(1) = z.cross(x);
  world_T_wrist.linear().col(2) = z;
  // The grasp centre in the wrist frame: x = 0 (midway between the sides at any opening), the
  // mean lateral offset, the fingers' length below the wrist.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& t : fingertips_in_wrist_m(geometry, geometry.max_opening_m))
    centroid += t;
  if (!geometry.fingertips.empty()) centroid /= static_cast<double>(geometry.fingertips.size());
  centroid.x() = 0.0;
  world_T_wrist.translation() = fingertip_centre_m - world_T_wrist.linear() * centroid;
  return world_T_wrist;
}

}  // namespace papertrack::robot
