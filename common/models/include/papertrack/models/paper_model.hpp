#pragma once
// The paper models (docs/models.md): one interface, three implementations selectable at
// run time. A model turns what the 3D estimation made of the latest detections into the whole
// sheet: a grid of nodes over the paper with normals, every marker's pose (also where it is
// hidden), and the sheet's centre frame.
//
// Models know nothing of images or cameras: what they are given of a camera is a ray per dot (its
// centre, the direction through the undistorted dot, and the focal length that turns an angle
// into pixels), made by the caller from the calibrated rig (papertrack::tracking).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "papertrack/estimation/marker_pose.hpp"
#include "papertrack/geometry/pose.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace papertrack::models {

using geometry::Pose3;

/// One dot of one marker as one camera saw it, as a ray in the world frame.
struct DotRay {
  int marker_id = 0;
  int bar = 0;
  int index = 0;
  Eigen::Vector2d paper_mm = Eigen::Vector2d::Zero();
  std::size_t camera_index = 0;
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();    // camera centre
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // unit, through the undistorted dot
  double focal_px = 1.0;  // angle (rad) x focal_px ~ reprojection error in pixels
};

/// What one update consumes. Spans stay valid for the duration of update() only.
struct ModelInput {
  double time_s = 0.0;  // capture time of the newest data in this input
  /// Marker poses of this update (PoseEstimator::estimate), ascending ids.
  std::span<const estimation::MarkerPose> poses;
  /// Every observed dot of every fresh camera (the isometric model fits these; the others may
  /// ignore them).
  std::span<const DotRay> rays;
};

/// Nodes over the paper, row-major: node (c, r) at index r * cols + c, paper position
/// paper_mm[r * cols + c] (a regular grid from (0,0) to the paper's size).
struct SurfaceGrid {
  int cols = 0;
  int rows = 0;
  std::vector<Eigen::Vector2d> paper_mm;
  std::vector<Eigen::Vector3d> nodes_m;  // world
  std::vector<Eigen::Vector3d> normals;  // unit, world, along paper +z (out of the back face)
};

struct MarkerState {
  int id = 0;
  bool seen = false;                         // in this update's poses
  Pose3 world_T_marker = Pose3::Identity();  // the marker frame of estimation/observation.hpp
};

enum class ModelKind { kSoftMax, kPhysics, kIsometric };
std::string_view to_string(ModelKind kind);

/// Everything an update yields.
struct PaperState {
  ModelKind kind = ModelKind::kSoftMax;
  bool initialised = false;  // false until the first update with data
  bool stale = true;         // this update had no usable data; the state is the last good one
  SurfaceGrid surface;
  std::vector<MarkerState> markers;  // every marker of the layout, ascending id
  /// The sheet's centre frame: origin at the paper's centre, x along the long edge, z the front
  /// face's normal (paper -z), to world.
  Pose3 world_T_sheet = Pose3::Identity();
  markers::Face face_up = markers::Face::kFront;  // the face whose normal points to world +z
  /// RMS distance of the observed marker centres from the model's, metres (the fit's residual).
  double residual_rms_m = 0.0;
  double data_time_s = 0.0;        // capture time of the newest data the state is made from
  double update_duration_s = 0.0;  // wall time of the last update() call
  std::uint64_t updates = 0;       // updates with data so far
};

class PaperModel {
 public:
  virtual ~PaperModel() = default;
  PaperModel() = default;
  PaperModel(const PaperModel&) = delete;
  PaperModel& operator=(const PaperModel&) = delete;

  virtual ModelKind kind() const = 0;
  /// Updates the model. Input without a usable pose (no data, NaN, unknown ids) keeps the last
  /// state and marks it stale; it never throws for bad data.
  virtual const PaperState& update(const ModelInput& input) = 0;
  virtual const PaperState& state() const = 0;
  /// Forgets everything: the next update starts afresh.
  virtual void reset() = 0;
};

}  // namespace papertrack::models
