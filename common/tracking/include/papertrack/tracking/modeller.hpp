#pragma once
// The modeller service's core (docs/services/modeller.md), free of DDS: the cameras known so far
// (a fixed rig, or calibrations as they arrive), one PaperTracker over them rebuilt when they
// change, and the batching of frames into model updates: every frame stored since the last
// update() is taken in by one model update, and a camera's newer frame replaces its older one
// before the model saw it.
//
// Not thread-safe (one per waitset loop).

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "papertrack/estimation/observation.hpp"
#include "papertrack/geometry/camera.hpp"
#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/node_confidence.hpp"
#include "papertrack/models/paper_model.hpp"
#include "papertrack/tracking/tracker.hpp"

namespace papertrack::tracking {

/// One camera frame (its detections) as the modeller names it in what it publishes.
struct FrameId {
  std::string camera_id;
  std::uint64_t frame_number = 0;
  std::int64_t capture_time_ns = 0;  // the wire's clock (ns); the tracker gets it in seconds
};

class Modeller {
 public:
  /// `max_frames_per_update`: how many frames an update lists at most (the newest are kept).
  Modeller(markers::SheetLayout layout, TrackerOptions options,
           std::size_t max_frames_per_update = 16);

  /// Fixed cameras: later calibrations (on_camera) are then ignored. Builds the tracker.
  void use_rig(const geometry::CameraRig& rig);
  /// A camera's calibration arrived; true when it changed the cameras. The tracker is rebuilt
  /// before the next frame (calibrations that arrive together cost one rebuild).
  bool on_camera(const geometry::PinholeCamera& camera);

  /// The tracker's index of this camera, after a rebuild if calibrations changed; nothing when
  /// the camera is not known (no calibration yet).
  std::optional<std::size_t> camera_index(std::string_view camera_id);
  /// The ids of the tracker's cameras, in their index order (after a rebuild if needed).
  const std::vector<std::string>& camera_ids();

  /// One camera's frame, its markers the dot pixels of `camera_index` (from
  /// camera_index(frame.camera_id)): stored for the next update(). True when it replaced the
  /// camera's latest (PaperTracker::store); false for an unknown index, or an older frame.
  bool on_frame(const FrameId& frame, std::size_t camera_index,
                std::span<const estimation::MarkerPixels> markers);

  /// One model update of everything stored since the last; the state to publish, or nullptr
  /// when nothing was stored. frames() are the frames it took in, confidence() how far to trust
  /// each of its nodes (models::node_confidence).
  const models::PaperState* update();
  const std::vector<FrameId>& frames() const { return frames_; }
  const std::vector<models::NodeConfidence>& confidence() const { return confidence_; }

  std::size_t camera_count() const { return cameras_.size(); }
  /// Frames stored (on_frame calls with a known index) and taken in by updates so far.
  std::uint64_t deliveries() const { return deliveries_; }
  std::uint64_t updates() const { return updates_; }
  /// Frames replaced by their camera's next before an update took them in.
  std::uint64_t superseded() const { return superseded_; }
  std::uint64_t rebuilds() const { return rebuilds_; }
  /// Wall time of the last tracker build, s.
  double last_build_s() const { return last_build_s_; }
  /// Mean tracker time per update since the last call, ms: in all, and of it the estimation.
  std::pair<double, double> take_mean_update_ms();

 private:
  void rebuild_if_needed();
  void rebuild();

  markers::SheetLayout layout_;
  TrackerOptions options_;
  std::size_t max_frames_;
  bool fixed_ = false;
  bool dirty_ = false;  // calibrations changed since the tracker was built
  std::map<std::string, geometry::PinholeCamera, std::less<>> cameras_;
  std::vector<std::string> ids_;  // by tracker index
  std::map<std::string, std::size_t, std::less<>> index_;
  std::optional<PaperTracker> tracker_;
  std::map<std::size_t, FrameId> pending_;          // by camera index: stored, not yet modelled
  std::vector<FrameId> frames_;                     // the last update's
  std::vector<models::NodeConfidence> confidence_;  // the last update's, per node
  std::uint64_t stores_ = 0;                        // since the last update
  std::uint64_t deliveries_ = 0, updates_ = 0, superseded_ = 0, reported_ = 0, rebuilds_ = 0;
  double update_s_ = 0, estimation_s_ = 0;
  double last_build_s_ = 0;
};

/// Same intrinsics, distortion, image size, pose and frame rate (exactly).
bool same_calibration(const geometry::PinholeCamera& a, const geometry::PinholeCamera& b);

}  // namespace papertrack::tracking
