#pragma once
// The tracking loop of the paper (section V): cameras deliver detections asynchronously; each
// delivery replaces that camera's latest, the marker poses are estimated from every camera's
// fresh detections, every observed dot becomes a world ray, and the paper model is updated.
// What the modeller service, the offline reconstruction and the evaluation all call.
//
// deliver() is the paper's loop: one model update per delivery. store() + update() split it, so
// that a consumer that fell behind (several cameras' detections waiting at once) takes them all in
// with one model update instead of one each: the newest data is modelled sooner, and the update
// rate adapts to the CPU there is.
//
// Not thread-safe: one tracker per thread (deliveries from several threads must be serialised).

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "papertrack/estimation/latest_observations.hpp"
#include "papertrack/estimation/observation.hpp"
#include "papertrack/estimation/pose_estimator.hpp"
#include "papertrack/geometry/camera.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/make_model.hpp"
#include "papertrack/models/paper_model.hpp"

namespace papertrack::tracking {

struct TrackerOptions {
  models::ModelKind model = models::ModelKind::kPhysics;
  models::ModelOptions model_options;
  estimation::EstimatorOptions estimator;
  /// A camera's latest detections take part while they are at most this much older than the
  /// newest delivery of any camera (estimation::LatestObservations).
  double max_data_age_s = 0.1;
};

/// Wall time of the last update(), by stage.
struct TrackerTiming {
  double estimation_s = 0.0;  // input checks (in store), PoseEstimator::estimate, dot rays
  double model_s = 0.0;       // PaperModel::update
  double total_s = 0.0;
};

/// What the last update() did with the deliveries stored since the update before it.
struct UpdateStats {
  int deliveries = 0;       // store() calls taken in (1 for deliver())
  int accepted = 0;         // of those, how many replaced their camera's latest (see store)
  int markers_dropped = 0;  // unknown id, or no valid dot left
  int dots_dropped = 0;     // non-finite pixel or an identity the marker does not have
  int fresh_cameras = 0;
  int poses = 0;
  int rays = 0;
};

class PaperTracker {
 public:
  /// Throws std::invalid_argument when there are no cameras or an option is out of range
  /// (from the estimator, the model or max_data_age_s).
  PaperTracker(std::vector<geometry::PinholeCamera> cameras, const markers::SheetLayout& layout,
               const TrackerOptions& options = {});
  ~PaperTracker();
  PaperTracker(PaperTracker&&) noexcept;
  PaperTracker& operator=(PaperTracker&&) noexcept;

  /// Camera `camera_index` saw these markers (possibly none) at `capture_time_s`: store them as
  /// its latest, for the next update(); true when they replaced it. The markers' own camera_index
  /// is ignored (the delivery's is used). The paper positions of the dots are looked up in the
  /// layout here, once (estimation::make_observation): markers of ids the layout does not have and
  /// dots with a non-finite pixel or an identity the marker lacks are dropped. A camera index out
  /// of range, a non-finite time or one older than that camera's latest changes nothing stored
  /// (false). Never throws for bad data.
  bool store(std::size_t camera_index, double capture_time_s,
             std::span<const estimation::MarkerPixels> markers);

  /// Estimates the poses from every fresh camera, updates the model, returns its state. When
  /// nothing was accepted since the last update, the model is updated with no data (it keeps its
  /// state and says it is stale).
  const models::PaperState& update();

  /// store() then update(): one model update per delivery, as in the paper.
  const models::PaperState& deliver(std::size_t camera_index, double capture_time_s,
                                    std::span<const estimation::MarkerPixels> markers);

  const models::PaperState& state() const;
  /// The poses and dot rays of the last update(); valid until the next call.
  std::span<const estimation::MarkerPose> last_poses() const;
  std::span<const models::DotRay> last_rays() const;
  const UpdateStats& last_stats() const;
  const TrackerTiming& last_timing() const;

  models::ModelKind model_kind() const;
  /// The model itself, for its own diagnostics (models::IsometricModel::last_solve()).
  const models::PaperModel& model() const;
  const std::vector<geometry::PinholeCamera>& cameras() const;
  const markers::SheetLayout& layout() const;
  /// Forgets every delivery and resets the model.
  void reset();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace papertrack::tracking
