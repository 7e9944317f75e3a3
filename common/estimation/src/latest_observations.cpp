#include "papertrack/estimation/latest_observations.hpp"

#include <cmath>
#include <stdexcept>

namespace papertrack::estimation {

LatestObservations::LatestObservations(std::size_t camera_count, double max_age_s)
    : cameras_(camera_count), max_age_s_(max_age_s) {
  if (camera_count == 0) throw std::invalid_argument("LatestObservations: no cameras");
  if (!std::isfinite(max_age_s) || max_age_s < 0) {
    throw std::invalid_argument("LatestObservations: max_age_s must be finite and >= 0");
  }
}

bool LatestObservations::update(std::size_t camera_index, double capture_time_s,
                                std::span<const MarkerObservation> markers) {
  if (camera_index >= cameras_.size() || !std::isfinite(capture_time_s)) return false;
  CameraSlot& slot = cameras_[camera_index];
  if (slot.time_s && capture_time_s < *slot.time_s) return false;
  slot.time_s = capture_time_s;
  slot.markers.assign(markers.begin(), markers.end());
  for (MarkerObservation& m : slot.markers)
    m.camera_index = camera_index;
  return true;
}

std::optional<double> LatestObservations::newest_time_s() const {
  std::optional<double> newest;
  for (const CameraSlot& slot : cameras_) {
    if (slot.time_s && (!newest || *slot.time_s > *newest)) newest = slot.time_s;
  }
  return newest;
}

std::optional<double> LatestObservations::capture_time_s(std::size_t camera_index) const {
  if (camera_index >= cameras_.size()) return std::nullopt;
  return cameras_[camera_index].time_s;
}

bool LatestObservations::is_fresh(std::size_t camera_index) const {
  if (camera_index >= cameras_.size() || !cameras_[camera_index].time_s) return false;
  return *newest_time_s() - *cameras_[camera_index].time_s <= max_age_s_;
}

std::span<const MarkerObservation> LatestObservations::fresh() {
  const std::optional<double> newest = newest_time_s();
  std::size_t count = 0;
  for (const CameraSlot& slot : cameras_) {
    if (!slot.time_s || *newest - *slot.time_s > max_age_s_) continue;
    for (const MarkerObservation& m : slot.markers) {
      // Assigning into kept elements reuses their dot buffers from call to call.
      if (count == fresh_.size()) fresh_.emplace_back();
      fresh_[count++] = m;
    }
  }
  return {fresh_.data(), count};
}

void LatestObservations::clear() {
  for (CameraSlot& slot : cameras_) {
    slot.time_s.reset();
    slot.markers.clear();
  }
}

}  // namespace papertrack::estimation
