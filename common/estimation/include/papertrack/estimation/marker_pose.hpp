#pragma once
// What the pose estimation gives for one marker (pose_estimator.hpp): its pose in the world and
// its dots. A header of its own so that the models, which consume poses, do not include the
// estimator and, through it, the camera model.

#include <Eigen/Core>
#include <cstddef>
#include <string_view>
#include <vector>

#include "papertrack/geometry/pose.hpp"

namespace papertrack::estimation {

enum class PoseSource { kSingleView, kMultiView };
std::string_view to_string(PoseSource source);

/// One observed dot of an estimated marker, in the world.
struct EstimatedDot {
  int bar = 0;
  int index = 0;
  Eigen::Vector2d paper_mm = Eigen::Vector2d::Zero();
  /// Triangulated when views >= 2; otherwise the point of the marker's plane (the pose) at the
  /// dot's paper position.
  Eigen::Vector3d world_m = Eigen::Vector3d::Zero();
  int views = 0;  // of the views used
};

struct MarkerPose {
  int marker_id = 0;
  /// Marker frame (observation.hpp: origin at the marker's centre, x, y, z along paper x, y, z)
  /// to world; its translation is the marker centre in the world.
  geometry::Pose3 world_T_marker = geometry::Pose3::Identity();
  std::vector<EstimatedDot> dots;
  PoseSource source = PoseSource::kSingleView;
  int views_used = 0;
  int views_dropped = 0;  // views that saw the marker but disagreed
  std::vector<std::size_t> cameras_used;
  /// RMS reprojection error of the pose over all dots of the views used, pixels.
  double residual_rms_px = 0.0;

  Eigen::Vector3d center_m() const { return world_T_marker.translation(); }
};

}  // namespace papertrack::estimation
