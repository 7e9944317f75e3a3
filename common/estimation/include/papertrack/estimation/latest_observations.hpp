#pragma once
// Asynchronous fusion (the paper, section V): cameras deliver detections at their own times; the
// estimate is made from the latest delivery of each camera, as long as it is recent enough compared
// with the newest one, so that the model can update whenever any camera delivers (as in the paper).

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "papertrack/estimation/observation.hpp"

namespace papertrack::estimation {

class LatestObservations {
 public:
  /// Throws std::invalid_argument when camera_count is 0 or max_age_s is negative or not finite.
  explicit LatestObservations(std::size_t camera_count, double max_age_s = 0.1);

  /// Replaces what camera `camera_index` delivered last with these markers (possibly none: it
  /// saw nothing), captured at `capture_time_s`. The markers' camera_index is set to
  /// `camera_index`. Returns false and changes nothing when the index is out of range, the time
  /// is not finite, or it is older than the camera's latest delivery (out of order).
  bool update(std::size_t camera_index, double capture_time_s,
              std::span<const MarkerObservation> markers);

  /// Capture time of the newest delivery of any camera; nothing before the first.
  std::optional<double> newest_time_s() const;
  /// Capture time of a camera's latest delivery; nothing if it has delivered none (or the index is
  /// out of range).
  std::optional<double> capture_time_s(std::size_t camera_index) const;
  /// True when the camera has delivered and its latest capture is at most max_age_s older than
  /// the newest delivery.
  bool is_fresh(std::size_t camera_index) const;

  /// The markers of all fresh cameras, camera by camera: the input of PoseEstimator::estimate.
  /// The span stays valid until the next call of update, fresh or clear.
  std::span<const MarkerObservation> fresh();

  std::size_t camera_count() const { return cameras_.size(); }
  double max_age_s() const { return max_age_s_; }
  /// Forgets every delivery.
  void clear();

 private:
  struct CameraSlot {
    std::optional<double> time_s;
    std::vector<MarkerObservation> markers;
  };
  std::vector<CameraSlot> cameras_;
  double max_age_s_ = 0.1;
  std::vector<MarkerObservation> fresh_;
};

}  // namespace papertrack::estimation
