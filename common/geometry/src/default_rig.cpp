#include "papertrack/geometry/default_rig.hpp"

#include <array>
#include <cmath>
#include <numbers>

namespace papertrack::geometry {
namespace {

double radians(double degrees) {
  return degrees * std::numbers::pi / 180.0;
}

CameraIntrinsics lens(double fx, double fy, double cx, double cy, Distortion distortion) {
  CameraIntrinsics k;
  k.fx = fx;
  k.fy = fy;
  k.cx = cx;
  k.cy = cy;
  k.distortion = distortion;
  k.width_px = 1280;
  k.height_px = 960;
  return k;
}

CameraRig rig_of(const std::vector<CameraMount>& mounts, double frame_rate_hz) {
  std::vector<PinholeCamera> cameras;
  for (const CameraMount& mount : mounts) {
    cameras.emplace_back(mount.id, mount.intrinsics, mount.world_T_camera(), frame_rate_hz);
  }
  return CameraRig(std::move(cameras), default_workspace());
}

}  // namespace

Pose3 CameraMount::world_T_camera() const {
  const double a = radians(azimuth_deg), t = radians(tilt_deg);
  const Eigen::Vector3d axis(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), -std::cos(t));
  // Untilted, the image top faces the azimuth; tilted, the horizon stays level.
  const Eigen::Vector3d up =
      tilt_deg == 0.0 ? Eigen::Vector3d(std::cos(a), std::sin(a), 0.0) : Eigen::Vector3d::UnitZ();
  Pose3 pose = look_at(position_m, position_m + axis, up);
  pose.linear() = pose.linear() * Eigen::AngleAxisd(radians(roll_deg), Eigen::Vector3d::UnitZ());
  // Rounding leaves entries of ~1e-17 where the design has zeros; keep the files readable.
  pose.linear() = pose.linear().unaryExpr([](double v) { return std::abs(v) < 1e-15 ? 0.0 : v; });
  return pose;
}

Eigen::Vector3d CameraMount::axis_on_table_m() const {
  const Eigen::Vector3d axis = world_T_camera().linear().col(2);
  return position_m + axis * (-position_m.z() / axis.z());
}

std::vector<CameraMount> default_rig_mounts() {
  // Designed with rig_coverage (docs/rig.md): cam0 looks straight down on the whole workspace;
  // cam1 and cam2 hang beside it and look out over the -x and +x halves; cam3 and cam4 hang over
  // the long edges and look in across the table. Each lens has its own small, plausible
  // calibration, as real ones would.
  auto mount = [](const char* id, Eigen::Vector3d position_m, double azimuth_deg, double tilt_deg,
                  CameraIntrinsics intrinsics) {
    return CameraMount{id, position_m, azimuth_deg, tilt_deg, 0.0, intrinsics};
  };
  // clang-format off
  const std::vector<CameraMount> mounts = {
    //     id      position (m)             azim.   tilt   fx      fy      cx     cy     k1      k2     p1       p2       k3
    mount("cam0", {  0.000,  0.000, 0.885 },  90.0,  0.0, lens(1131.8, 1132.4, 642.3, 477.9, {-0.087, 0.046,  1.2e-4, -0.8e-4, -0.011})),
    mount("cam1", {  0.120,  0.000, 0.800 }, 180.0, 20.0, lens(1394.6, 1395.1, 637.2, 481.6, {-0.061, 0.032, -0.9e-4,  1.5e-4,  0.0})),
    mount("cam2", { -0.130,  0.000, 0.800 },   0.0, 20.0, lens(1396.9, 1397.7, 640.8, 476.4, {-0.058, 0.027,  1.4e-4,  0.6e-4,  0.0})),
    mount("cam3", { -0.030,  0.385, 0.800 }, -90.0, 20.0, lens(1393.2, 1393.5, 636.5, 483.0, {-0.064, 0.035, -1.1e-4, -1.3e-4,  0.0})),
    mount("cam4", { -0.055, -0.425, 0.815 },  80.0, 20.0, lens(1397.4, 1398.3, 643.1, 478.8, {-0.059, 0.030,  0.7e-4,  1.0e-4,  0.0})),
  };
  // clang-format on
  return mounts;
}

Workspace default_workspace() {
  return {-0.5, 0.5, -0.35, 0.35};
}

CameraRig make_default_rig(double frame_rate_hz) {
  return rig_of(default_rig_mounts(), frame_rate_hz);
}

CameraRig load_rig_or_default(const std::optional<std::filesystem::path>& folder) {
  return folder ? load_rig(*folder) : make_default_rig();
}

CameraMount aimed_mount(std::string id, const Eigen::Vector3d& position_m,
                        const Eigen::Vector3d& target_m, CameraIntrinsics intrinsics) {
  const Eigen::Vector3d d = target_m - position_m;
  const double degrees = 180.0 / std::numbers::pi;
  return CameraMount{std::move(id),
                     position_m,
                     std::atan2(d.y(), d.x()) * degrees,
                     std::atan2(d.head<2>().norm(), -d.z()) * degrees,
                     0.0,
                     intrinsics};
}

Eigen::Vector3d pickup_hold_point_m() {
  return {0.0, 0.0, 0.28};
}

std::vector<CameraMount> pickup_rig_mounts() {
  // Measured with pickup_eval --rig (docs/pickup.md): cameras at the sides (+-y) alone saw each
  // hanging face from one direction, and a marker seen once on a bent sheet gives its depth to
  // several mm; from the diagonals each face is seen twice.
  std::vector<CameraMount> mounts = default_rig_mounts();
  const Eigen::Vector3d hold = pickup_hold_point_m();
  const std::array<Eigen::Vector3d, 4> corners = {
      Eigen::Vector3d{0.35, 0.50, 0.60}, Eigen::Vector3d{-0.35, -0.50, 0.60},
      Eigen::Vector3d{-0.35, 0.50, 0.60}, Eigen::Vector3d{0.35, -0.50, 0.60}};
  for (std::size_t k = 0; k < corners.size(); ++k) {
    CameraMount& m = mounts[k + 1];
    m = aimed_mount(m.id, corners[k], hold, m.intrinsics);
  }
  return mounts;
}

CameraRig make_pickup_rig(double frame_rate_hz) {
  return rig_of(pickup_rig_mounts(), frame_rate_hz);
}

}  // namespace papertrack::geometry
