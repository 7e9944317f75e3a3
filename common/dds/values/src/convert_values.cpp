#include "papertrack/dds/convert_values.hpp"

#include <cmath>

namespace papertrack::dds {

papertrack_msg_Pose to_msg(const Eigen::Isometry3d& pose) {
  papertrack_msg_Pose m{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      m.rotation[3 * r + c] = pose.linear()(r, c);
    m.translation_m[r] = pose.translation()(r);
  }
  return m;
}

Eigen::Isometry3d from_msg(const papertrack_msg_Pose& m) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      pose.linear()(r, c) = m.rotation[3 * r + c];
    pose.translation()(r) = m.translation_m[r];
  }
  return pose;
}

papertrack_msg_QuatPose to_quat_msg(const Eigen::Isometry3d& pose) {
  Eigen::Quaterniond q(pose.rotation());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  papertrack_msg_QuatPose m{};
  m.quaternion_wxyz[0] = q.w();
  m.quaternion_wxyz[1] = q.x();
  m.quaternion_wxyz[2] = q.y();
  m.quaternion_wxyz[3] = q.z();
  for (int r = 0; r < 3; ++r)
    m.translation_m[r] = pose.translation()(r);
  return m;
}

Eigen::Isometry3d from_msg(const papertrack_msg_QuatPose& m) {
  const Eigen::Quaterniond q(m.quaternion_wxyz[0], m.quaternion_wxyz[1], m.quaternion_wxyz[2],
                             m.quaternion_wxyz[3]);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = q.normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(m.translation_m[0], m.translation_m[1], m.translation_m[2]);
  return pose;
}

bool is_finite(const papertrack_msg_QuatPose& m) {
  for (double v : m.quaternion_wxyz)
    if (!std::isfinite(v)) return false;
  for (double v : m.translation_m)
    if (!std::isfinite(v)) return false;
  return true;
}

bool is_unit_quaternion(const papertrack_msg_QuatPose& m, double tolerance) {
  double norm2 = 0.0;
  for (double v : m.quaternion_wxyz)
    norm2 += v * v;
  return std::isfinite(norm2) && std::abs(std::sqrt(norm2) - 1.0) <= tolerance;
}

papertrack_msg_Vec3 to_msg(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
Eigen::Vector3d from_msg(const papertrack_msg_Vec3& v) {
  return {v.x, v.y, v.z};
}

papertrack_msg_Face to_msg(markers::Face face) {
  return face == markers::Face::kBack ? papertrack_msg_FACE_BACK : papertrack_msg_FACE_FRONT;
}
markers::Face from_msg(papertrack_msg_Face face) {
  return face == papertrack_msg_FACE_BACK ? markers::Face::kBack : markers::Face::kFront;
}

}  // namespace papertrack::dds
