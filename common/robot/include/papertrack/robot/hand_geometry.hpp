#pragma once
// The kinematics every user of the hands shares: where the fingertips are for a wrist pose and a
// finger opening. A hand is a wrist with fingertips at the end of straight fingers of one length;
// the fingertips sit on two sides of the wrist's x axis (thumb side -x, finger side +x) and close
// towards each other along x. Fingertips are spheres covered in rubber.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "papertrack/robot/robot_types.hpp"

namespace papertrack::robot {

struct FingertipPlacement {
  int side = -1;           // -1: thumb side (-x), +1: finger side (+x)
  double lateral_m = 0.0;  // offset along the wrist's y axis
};

struct HandGeometry {
  double finger_length_m = 0.10;      // wrist to fingertip centres, along -z of the wrist
  double fingertip_radius_m = 0.010;  // the rubber-covered tip
  double fingertip_friction = 1.0;    // Coulomb coefficient of rubber on paper
  double min_opening_m = 0.0;         // fingertips touching: 2 x radius is the physical minimum
  double max_opening_m = 0.16;
  std::vector<FingertipPlacement> fingertips;

  /// The paper's bulging hand: a thumb against two fingers side by side.
  static HandGeometry three_finger();
  /// A two-finger precision grasp (thumb and index), the pinching hand.
  static HandGeometry two_finger();
};

/// Fingertip centres in the wrist frame for an opening (clamped to the geometry's range).
std::vector<Eigen::Vector3d> fingertips_in_wrist_m(const HandGeometry& geometry,
                                                   double finger_opening_m);

/// Fingertip centres in the world.
std::vector<Eigen::Vector3d> fingertips_in_world_m(const HandGeometry& geometry,
                                                   const Eigen::Isometry3d& world_T_wrist,
                                                   double finger_opening_m);

/// The wrist pose that puts the grasp centre (midway between the thumb side and the finger side,
/// on the mean lateral offset) at `fingertip_centre_m`, with the closing direction along
/// `closing_dir` (projected to be orthogonal to `up`), the fingers reaching down
/// against `up` (the wrist's +z is `up`). Throws std::invalid_argument if closing_dir is parallel
/// to up or either is zero.
Eigen::Isometry3d wrist_for_fingertips(const HandGeometry& geometry,
                                       const Eigen::Vector3d& fingertip_centre_m,
                                       const Eigen::Vector3d& closing_dir,
                                       const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace papertrack::robot
