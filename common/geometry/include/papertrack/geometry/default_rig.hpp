#pragma once
// The default rig (deploy/rig/default, docs/rig.md): five 1280 x 960 cameras 0.8-1.0 m above a
// 1.0 x 0.7 m table workspace centred at the world origin, one looking straight down and four
// tilted by 20 degrees, so that an A4 sheet anywhere in the workspace is seen whole by at least two
// of them. Generated, not measured: a starting point and the simulator's rig until a real rig is
// calibrated.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "papertrack/geometry/camera.hpp"
#include "papertrack/geometry/camera_rig.hpp"

namespace papertrack::geometry {

/// Where one camera of a designed rig hangs and where it looks.
struct CameraMount {
  std::string id;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // centre of projection, world frame
  /// Direction of the tilt on the table, degrees from world +x towards +y; for an untilted camera
  /// the direction the top of its image faces.
  double azimuth_deg = 0.0;
  /// Angle between the optical axis and straight down (world -z).
  double tilt_deg = 0.0;
  /// Turn of the image about the optical axis, degrees; 0 keeps the horizon level (image top
  /// towards the far side), 90 puts the image's long side along the tilt.
  double roll_deg = 0.0;
  CameraIntrinsics intrinsics;

  /// world_T_camera of this mount.
  Pose3 world_T_camera() const;
  /// Where the optical axis meets the table (z = 0).
  Eigen::Vector3d axis_on_table_m() const;
};

/// The mounts of the default rig, cam0 (straight down, centre) to cam4.
std::vector<CameraMount> default_rig_mounts();

/// The workspace the default rig is designed for: x in [-0.5, 0.5], y in [-0.35, 0.35].
Workspace default_workspace();

/// The default rig at 15 or 30 Hz (any rate > 0 is accepted; those two are what the cameras do).
CameraRig make_default_rig(double frame_rate_hz = 15.0);

/// The rig of a calibration folder (load_rig), or the default rig at 15 Hz when none is named:
/// what every program's --rig flag means.
CameraRig load_rig_or_default(const std::optional<std::filesystem::path>& folder);

/// A mount at position_m whose optical axis passes through target_m, horizon level (roll 0).
CameraMount aimed_mount(std::string id, const Eigen::Vector3d& position_m,
                        const Eigen::Vector3d& target_m, CameraIntrinsics intrinsics);

/// Where the pick-up rig's four outer cameras look: the held sheet's middle when the task
/// controller presents it (task::PickupConfig::present_*, docs/task.md), metres.
Eigen::Vector3d pickup_hold_point_m();

/// The pick-up rig (deploy/rig/pickup, docs/rig.md): the default rig's cam0 straight down over
/// the table, and cam1-cam4 (the default lenses) 0.6 m high at the four diagonals of the
/// workspace's middle, aimed at pickup_hold_point_m(), so that a sheet held up by one hand is
/// seen on both hanging faces by two cameras each. The ceiling rig sees such a sheet nearly edge
/// on (docs/pickup.md); this one trades table coverage for that view.
std::vector<CameraMount> pickup_rig_mounts();
CameraRig make_pickup_rig(double frame_rate_hz = 15.0);

}  // namespace papertrack::geometry
