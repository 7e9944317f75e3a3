#pragma once
// Between the generated structs and the libraries' types. Units and frames are the libraries'
// (docs/topics.md); times on the wire are ns of Cyclone's clock (now_ns()).

#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "papertrack/dds/sample.hpp"
#include "papertrack/dds/topics.hpp"
#include "papertrack/geometry/camera.hpp"
#include "papertrack/models/paper_model.hpp"
#include "papertrack/sim/world_state.hpp"
#include "papertrack/vision/marker_detector.hpp"

namespace papertrack::dds {

papertrack_msg_Pose to_msg(const Eigen::Isometry3d& pose);
Eigen::Isometry3d from_msg(const papertrack_msg_Pose& pose);
papertrack_msg_Face to_msg(markers::Face face);
markers::Face from_msg(papertrack_msg_Face face);
papertrack_msg_ModelKind to_msg(models::ModelKind kind);
models::ModelKind from_msg(papertrack_msg_ModelKind kind);

// ---- CameraInfo <-> geometry::PinholeCamera
Owned<CameraInfoMsg> to_camera_info(const geometry::PinholeCamera& camera);
/// Throws std::invalid_argument for a calibration PinholeCamera refuses (NaN, fx <= 0, ...).
geometry::PinholeCamera to_camera(const CameraInfoMsg& info);

// ---- Paper2D <-> vision::DetectedMarker
struct Paper2DHeader {
  std::string camera_id;
  std::uint64_t frame_number = 0;
  std::int64_t capture_time_ns = 0;
  int width_px = 0;
  int height_px = 0;
  double detect_duration_ms = 0.0;
};
/// One frame's detections. Markers beyond the bound (kMaxMarkers: more than a sheet has, so
/// only spurious ones) are left out, lowest quality first. Throws std::length_error for a
/// camera id longer than 63 characters.
Owned<Paper2DMsg> to_paper2d(const Paper2DHeader& header,
                             std::span<const vision::DetectedMarker> markers);
Paper2DHeader header_of(const Paper2DMsg& message);
/// The detections (code from the id, dots up to kMaxDotsPerMarker). Validate first
/// (validate.hpp): this converts whatever it is given.
std::vector<vision::DetectedMarker> to_detected_markers(const Paper2DMsg& message);

// ---- Paper3D <-> models::PaperState
/// A camera frame (its Paper2D) that a model update took in.
struct FrameRef {
  std::string camera_id;
  std::uint64_t frame_number = 0;
  std::int64_t capture_time_ns = 0;
};
/// The state, and the frames the update took in. Throws std::length_error when the grid, the
/// marker list or the frames (kMaxCameras) exceed the bounds, or a camera id is too long.
Owned<Paper3DMsg> to_paper3d(const models::PaperState& state,
                             std::span<const FrameRef> frames = {});
/// Nodes come back in single precision (the wire's); paper_mm is rebuilt as the regular grid.
models::PaperState to_paper_state(const Paper3DMsg& message);
std::vector<FrameRef> frames_of(const Paper3DMsg& message);

// ---- WorldState <-> sim::WorldState (robot hands passed separately)
Owned<WorldStateMsg> to_world_state(const sim::WorldState& world, std::uint64_t step,
                                    std::span<const papertrack_msg_HandState> robot_hands = {});
sim::WorldState to_sim_world(const WorldStateMsg& message);

/// Seconds (library time) and ns (wire time).
inline std::int64_t to_ns(double seconds) {
  return static_cast<std::int64_t>(seconds * 1e9);
}
inline double to_seconds(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

}  // namespace papertrack::dds
