#include "papertrack/sim/hands.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace papertrack::sim {
namespace {

double radians(double deg) {
  return deg * std::numbers::pi / 180.0;
}

// Closest-point parameters of two segments p0 + s d1 and q0 + t d2, s, t in [0, 1].
void closest_parameters(const Eigen::Vector3d& p0, const Eigen::Vector3d& d1,
                        const Eigen::Vector3d& q0, const Eigen::Vector3d& d2, double& s,
                        double& t) {
  const Eigen::Vector3d r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kTiny = 1e-30;
  if (a <= kTiny && e <= kTiny) {
    s = t = 0.0;
    return;
  }
  if (a <= kTiny) {
    s = 0.0;
    t = std::clamp(f / e, 0.0, 1.0);
    return;
  }
  const double c = d1.dot(r);
  if (e <= kTiny) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
    return;
  }
  const double b = d1.dot(d2);
  const double denom = a * e - b * b;
  s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
}

Capsule capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  Capsule c;
  c.a_m = a;
  c.b_m = b;
  c.radius_m = r;
  return c;
}

// Largest amount by which a node of the sheet comes closer than `clearance` to a capsule.
double sheet_penetration(const HandShape& hand, const SheetMesh& sheet, double clearance) {
  double worst = -std::numeric_limits<double>::infinity();
  for (const Capsule& c : hand.parts) {
    const double reach = c.radius_m + clearance;
    const Eigen::Vector3d lo = c.a_m.cwiseMin(c.b_m).array() - reach;
    const Eigen::Vector3d hi = c.a_m.cwiseMax(c.b_m).array() + reach;
    for (const Eigen::Vector3d& p : sheet.nodes_m) {
      if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) continue;
      worst = std::max(worst, clearance - capsule_distance_m(c, p));
    }
  }
  return worst;
}

double table_penetration(const HandShape& hand) {
  double worst = -std::numeric_limits<double>::infinity();
  for (const Capsule& c : hand.parts) {
    worst = std::max(worst, c.radius_m - std::min(c.a_m.z(), c.b_m.z()));
  }
  return worst;
}

void translate(HandShape& hand, const Eigen::Vector3d& by) {
  for (Capsule& c : hand.parts) {
    c.a_m += by;
    c.b_m += by;
  }
}

// Unit direction of the mesh along paper x or y at a paper point (central difference, one-sided
// at the paper's edges through point_m's clamping).
Eigen::Vector3d paper_tangent(const SheetMesh& sheet, double x, double y, bool along_x) {
  constexpr double h = 0.5;  // mm
  const Eigen::Vector3d d = along_x ? sheet.point_m(x + h, y) - sheet.point_m(x - h, y)
                                    : sheet.point_m(x, y + h) - sheet.point_m(x, y - h);
  return d.normalized();
}

}  // namespace

HandShape make_hand(const HandPose& pose) {
  const Eigen::Vector3d& f = pose.forward;
  const Eigen::Vector3d& u = pose.up;
  if (std::abs(f.norm() - 1) > 1e-6 || std::abs(u.norm() - 1) > 1e-6 || std::abs(f.dot(u)) > 1e-6 ||
      !(pose.scale > 0) || !pose.palm_center_m.allFinite()) {
    throw std::invalid_argument(
        "make_hand: forward and up must be orthogonal unit vectors, scale > 0");
  }
  // Thumb side: a right hand lying palm down has its thumb on the left of its fingers.
  const Eigen::Vector3d s = (pose.left_hand ? -1.0 : 1.0) * u.cross(f);
  const double k = 1e-3 * pose.scale;  // mm at scale 1 -> metres
  const Eigen::Vector3d o = pose.palm_center_m;
  auto at = [&](double fw, double side, double height) {
    return Eigen::Vector3d(o + k * (fw * f + side * s + height * u));
  };
  // A direction in the palm plane turned from forward towards the thumb side by `deg`.
  auto turned = [&](double deg) {
    return Eigen::Vector3d(std::cos(radians(deg)) * f + std::sin(radians(deg)) * s);
  };

  HandShape hand;
  hand.grey = pose.grey;
  const double palm_r = 15.0;
  hand.parts.push_back(capsule(at(-35, 25, palm_r), at(35, 25, palm_r), k * palm_r));
  hand.parts.push_back(capsule(at(-35, -25, palm_r), at(35, -25, palm_r), k * palm_r));
  struct Finger {
    double side_mm, length_mm, spread_deg, radius_mm;
  };
  // Index, middle, ring, little.
  for (const Finger& g : {Finger{25, 68, 6, 8.5}, Finger{8, 75, 1, 8.5}, Finger{-9, 70, -4, 8.0},
                          Finger{-25, 55, -10, 7.5}}) {
    const Eigen::Vector3d knuckle = at(42, g.side_mm, g.radius_mm);
    hand.parts.push_back(
        capsule(knuckle, knuckle + k * g.length_mm * turned(g.spread_deg), k * g.radius_mm));
  }
  const Eigen::Vector3d thumb_base = at(-5, 32, 11);
  hand.parts.push_back(capsule(thumb_base, thumb_base + k * 55 * turned(40), k * 10));
  const double arm_r = 28.0;
  const Eigen::Vector3d wrist = at(-50, 0, arm_r);
  const Eigen::Vector3d back =
      -std::cos(pose.forearm_rise_rad) * f + std::sin(pose.forearm_rise_rad) * u;
  hand.parts.push_back(capsule(wrist, wrist + k * 230 * back, k * arm_r));
  return hand;
}

HandShape hand_on_sheet(const HandOnSheet& spec, const SheetMesh& sheet, double clearance_m) {
  return rest_hand_on_sheet(spec, sheet, clearance_m).shape;
}

RestingHand rest_hand_on_sheet(const HandOnSheet& spec, const SheetMesh& sheet,
                               double clearance_m) {
  const Eigen::Vector3d p = sheet.point_m(spec.x_mm, spec.y_mm);
  const Eigen::Vector3d n_front = sheet.front_normal(spec.x_mm, spec.y_mm);
  Eigen::Vector3d n = n_front;
  if (spec.side == HandOnSheet::Side::kBack ||
      (spec.side == HandOnSheet::Side::kUp && n_front.z() < 0)) {
    n = -n_front;
  }
  const Eigen::Vector3d tx = paper_tangent(sheet, spec.x_mm, spec.y_mm, true);
  const Eigen::Vector3d ty = paper_tangent(sheet, spec.x_mm, spec.y_mm, false);
  Eigen::Vector3d arm = std::cos(spec.arm_angle_rad) * tx + std::sin(spec.arm_angle_rad) * ty;
  arm -= arm.dot(n) * n;
  HandPose pose;
  pose.palm_center_m = p + spec.hover_m * n;
  pose.forward = -arm.normalized();
  pose.up = n;
  pose.left_hand = spec.left_hand;
  pose.scale = spec.scale;
  pose.grey = spec.grey;
  RestingHand rest;
  rest.shape = make_hand(pose);
  HandShape& hand = rest.shape;
  // Lift off the sheet and the table. A node beside a finger needs more than its depth of lift,
  // hence the iterations; the total lift is bounded so that a hand under a curl stays put.
  for (int iteration = 0; iteration < 60 && rest.lift_m < 0.1; ++iteration) {
    const double into_sheet = sheet_penetration(hand, sheet, clearance_m);
    const double into_table = table_penetration(hand);
    if (into_sheet <= 1e-7 && into_table <= 1e-7) break;
    if (into_sheet > 1e-7) {
      const double step = std::max(into_sheet, 1e-4);
      translate(hand, step * n);
      rest.lift_m += step;
    }
    if (into_table > 1e-7) {
      translate(hand, Eigen::Vector3d(0, 0, into_table + 1e-7));
      rest.lift_m += into_table + 1e-7;
    }
  }
  rest.clear =
      sheet_penetration(hand, sheet, clearance_m) <= 1e-7 && table_penetration(hand) <= 1e-7;
  return rest;
}

double segment_distance_m(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                          const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  double s = 0, t = 0;
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0;
  closest_parameters(p0, d1, q0, d2, s, t);
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

double capsule_distance_m(const Capsule& c, const Eigen::Vector3d& point) {
  const Eigen::Vector3d d = c.b_m - c.a_m;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((point - c.a_m).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (point - (c.a_m + t * d)).norm() - c.radius_m;
}

bool segment_hits_capsule(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                          const Capsule& c) {
  return segment_distance_m(from, to, c.a_m, c.b_m) < c.radius_m;
}

double sheet_clearance_m(const HandShape& hand, const SheetMesh& sheet) {
  double nearest = std::numeric_limits<double>::infinity();
  for (const Capsule& c : hand.parts) {
    for (const Eigen::Vector3d& p : sheet.nodes_m)
      nearest = std::min(nearest, capsule_distance_m(c, p));
  }
  return nearest;
}

bool hands_overlap(const HandShape& a, const HandShape& b) {
  for (const Capsule& ca : a.parts) {
    for (const Capsule& cb : b.parts) {
      if (segment_distance_m(ca.a_m, ca.b_m, cb.a_m, cb.b_m) < ca.radius_m + cb.radius_m) {
        return true;
      }
    }
  }
  return false;
}

}  // namespace papertrack::sim
