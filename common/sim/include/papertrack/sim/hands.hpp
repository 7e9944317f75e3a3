#pragma once
// Hand-like occluders: a palm, five fingers and a forearm made of capsules, posed freely or resting
// on the sheet at a paper point so that they move with it. Sizes are an adult's hand at scale 1
// (palm 80 x 100 mm and 30 mm thick, fingers 17 mm thick and 55-72 mm long, forearm 56 mm thick).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "papertrack/sim/world_state.hpp"

namespace papertrack::sim {

/// Where a hand is and how it is turned. The hand's frame: `forward` from wrist to fingertips,
/// `up` from the palm to the back of the hand (the palm faces -up), both unit and orthogonal.
struct HandPose {
  Eigen::Vector3d palm_center_m = Eigen::Vector3d::Zero();  // centre of the palm's underside
  Eigen::Vector3d forward = Eigen::Vector3d::UnitX();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  bool left_hand = false;          // mirrors the thumb to the other side
  double scale = 1.0;              // all sizes
  double forearm_rise_rad = 0.45;  // the forearm leaves the wrist this much above the palm plane
  double grey = 150.0;
};

/// The capsules of a hand: two for the palm, five fingers (thumb last but one) and the forearm
/// last. The palm's and fingers' undersides touch the plane through palm_center_m normal to `up`.
/// Throws std::invalid_argument if forward and up are not unit and orthogonal (to 1e-6) or scale
/// is not > 0.
HandShape make_hand(const HandPose& pose);

/// A hand resting on the sheet: its palm centre over a paper point, its arm leaving in a paper
/// direction, on the side of the sheet that faces up (or a chosen face). Realised on a mesh by
/// hand_on_sheet, so it follows the sheet as it moves and bends.
struct HandOnSheet {
  double x_mm = 105.0;  // paper point under the palm centre
  double y_mm = 148.5;
  double arm_angle_rad = 0.0;  // paper direction from palm to wrist, from paper +x to +y
  enum class Side { kUp, kFront, kBack } side = Side::kUp;
  bool left_hand = false;
  double scale = 1.0;
  double hover_m = 0.0;  // extra gap between palm and sheet
  double grey = 150.0;
};

/// The hand of `spec` on `sheet`: laid in the sheet's tangent plane at the paper point on the
/// chosen side (kUp: the side whose normal points up, world +z), then lifted along the normal
/// until no node of the sheet lies within clearance_m of a capsule and no capsule dips below the
/// table (z = 0). Throws std::invalid_argument for a malformed mesh.
HandShape hand_on_sheet(const HandOnSheet& spec, const SheetMesh& sheet,
                        double clearance_m = 0.5e-3);

/// hand_on_sheet with what it had to do: how far the hand was lifted off its paper point along
/// the normal, and whether it ended clear of sheet and table (false when a bounded lift of 0.1 m
/// did not get it clear, e.g. under a rolled curl).
struct RestingHand {
  HandShape shape;
  double lift_m = 0.0;
  bool clear = true;
};
RestingHand rest_hand_on_sheet(const HandOnSheet& spec, const SheetMesh& sheet,
                               double clearance_m = 0.5e-3);

/// Shortest distance between the segments p0..p1 and q0..q1 (either may be a point).
double segment_distance_m(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                          const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);

/// Distance from a point to a capsule's surface; negative inside.
double capsule_distance_m(const Capsule& capsule, const Eigen::Vector3d& point);

/// True when the segment from..to passes through the inside of the capsule (closer to its axis
/// than its radius).
bool segment_hits_capsule(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                          const Capsule& capsule);

/// Smallest distance from a node of the sheet to the surface of a capsule of the hand (negative
/// when a node is inside the hand).
double sheet_clearance_m(const HandShape& hand, const SheetMesh& sheet);

/// True when two hands overlap (some capsule of one intersects some capsule of the other).
bool hands_overlap(const HandShape& a, const HandShape& b);

}  // namespace papertrack::sim
