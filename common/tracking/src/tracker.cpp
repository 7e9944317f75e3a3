#include "papertrack/tracking/tracker.hpp"

#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <utility>

namespace papertrack::tracking {
namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
}  // namespace

struct PaperTracker::Impl {
  markers::SheetLayout layout;
  TrackerOptions options;
  estimation::PoseEstimator estimator;
  estimation::LatestObservations latest;
  std::unique_ptr<models::PaperModel> model;

  std::vector<estimation::MarkerObservation> cleaned;
  // Each camera's latest dots as world rays, made when they are stored: an update takes in one
  // new camera and reuses the others' (back-projection undistorts every dot: the costly part).
  std::vector<std::vector<models::DotRay>> camera_rays;
  std::span<const estimation::MarkerPose> poses;
  std::vector<models::DotRay> rays;
  UpdateStats pending;           // the stores since the last update
  UpdateStats stats;             // the last update's
  double pending_store_s = 0.0;  // time in those stores (counted as the update's estimation)
  TrackerTiming timing;

  Impl(std::vector<geometry::PinholeCamera> cameras, const markers::SheetLayout& l,
       const TrackerOptions& o)
      : layout(l),
        options(o),
        estimator(std::move(cameras), o.estimator),
        latest(estimator.cameras().size(), o.max_data_age_s),
        model(models::make_model(o.model, l, o.model_options)),
        camera_rays(estimator.cameras().size()) {}

  /// The delivery with paper positions from the layout and what the layout does not know
  /// removed: the one lookup of the detections' path (estimation::make_observation).
  void clean(std::span<const estimation::MarkerPixels> markers) {
    cleaned.clear();
    for (const estimation::MarkerPixels& marker : markers) {
      std::optional<estimation::MarkerObservation> out =
          estimation::make_observation(layout, marker);
      if (out) pending.dots_dropped += static_cast<int>(marker.dots.size() - out->dots.size());
      if (!out || out->dots.empty()) {
        ++pending.markers_dropped;
        continue;
      }
      cleaned.push_back(std::move(*out));
    }
  }

  /// The rays of camera `camera_index`'s markers, into camera_rays.
  void make_rays(std::size_t camera_index, std::span<const estimation::MarkerObservation> markers) {
    std::vector<models::DotRay>& out = camera_rays[camera_index];
    out.clear();
    const geometry::PinholeCamera& camera = estimator.cameras()[camera_index];
    const double focal_px = 0.5 * (camera.intrinsics().fx + camera.intrinsics().fy);
    for (const auto& obs : markers) {
      for (const auto& dot : obs.dots) {
        const geometry::Ray3 ray = camera.back_project(dot.pixel_px);
        if (!ray.origin.allFinite() || !ray.direction.allFinite()) continue;
        out.push_back(models::DotRay{.marker_id = obs.marker_id,
                                     .bar = dot.bar,
                                     .index = dot.index,
                                     .paper_mm = dot.paper_mm,
                                     .camera_index = camera_index,
                                     .origin_m = ray.origin,
                                     .direction = ray.direction,
                                     .focal_px = focal_px});
      }
    }
  }
};

PaperTracker::PaperTracker(std::vector<geometry::PinholeCamera> cameras,
                           const markers::SheetLayout& layout, const TrackerOptions& options)
    : impl_(std::make_unique<Impl>(std::move(cameras), layout, options)) {}

PaperTracker::~PaperTracker() = default;
PaperTracker::PaperTracker(PaperTracker&&) noexcept = default;
PaperTracker& PaperTracker::operator=(PaperTracker&&) noexcept = default;

bool PaperTracker::store(std::size_t camera_index, double capture_time_s,
                         std::span<const estimation::MarkerPixels> markers) {
  Impl& m = *impl_;
  const auto start = Clock::now();
  m.clean(markers);
  const bool accepted = m.latest.update(camera_index, capture_time_s, m.cleaned);
  if (accepted) m.make_rays(camera_index, m.cleaned);
  ++m.pending.deliveries;
  m.pending.accepted += accepted ? 1 : 0;
  m.pending_store_s += seconds_since(start);
  return accepted;
}

const models::PaperState& PaperTracker::update() {
  Impl& m = *impl_;
  const auto start = Clock::now();
  m.stats = std::exchange(m.pending, UpdateStats{});
  m.timing = TrackerTiming{};
  m.poses = {};
  m.rays.clear();

  models::ModelInput input;
  if (m.stats.accepted > 0) {
    const std::span<const estimation::MarkerObservation> fresh = m.latest.fresh();
    // Camera by camera, as fresh() orders the markers.
    for (std::size_t c = 0; c < m.latest.camera_count(); ++c) {
      if (!m.latest.is_fresh(c)) continue;
      ++m.stats.fresh_cameras;
      m.rays.insert(m.rays.end(), m.camera_rays[c].begin(), m.camera_rays[c].end());
    }
    m.poses = m.estimator.estimate(fresh);
    input.time_s = *m.latest.newest_time_s();
    input.poses = m.poses;
    input.rays = m.rays;
  } else {
    // Nothing usable: the model keeps its state and says so.
    input.time_s = m.model->state().data_time_s;
  }
  m.stats.poses = static_cast<int>(m.poses.size());
  m.stats.rays = static_cast<int>(m.rays.size());
  const auto model_start = Clock::now();
  m.timing.estimation_s = std::exchange(m.pending_store_s, 0.0) +
                          std::chrono::duration<double>(model_start - start).count();
  const models::PaperState& state = m.model->update(input);
  m.timing.model_s = seconds_since(model_start);
  m.timing.total_s = m.timing.estimation_s + m.timing.model_s;
  return state;
}

const models::PaperState& PaperTracker::deliver(std::size_t camera_index, double capture_time_s,
                                                std::span<const estimation::MarkerPixels> markers) {
  store(camera_index, capture_time_s, markers);
  return update();
}

const models::PaperState& PaperTracker::state() const {
  return impl_->model->state();
}
std::span<const estimation::MarkerPose> PaperTracker::last_poses() const {
  return impl_->poses;
}
std::span<const models::DotRay> PaperTracker::last_rays() const {
  return impl_->rays;
}
const UpdateStats& PaperTracker::last_stats() const {
  return impl_->stats;
}
const TrackerTiming& PaperTracker::last_timing() const {
  return impl_->timing;
}
models::ModelKind PaperTracker::model_kind() const {
  return impl_->model->kind();
}
const models::PaperModel& PaperTracker::model() const {
  return *impl_->model;
}
const std::vector<geometry::PinholeCamera>& PaperTracker::cameras() const {
  return impl_->estimator.cameras();
}
const markers::SheetLayout& PaperTracker::layout() const {
  return impl_->layout;
}

void PaperTracker::reset() {
  impl_->latest.clear();
  for (auto& rays : impl_->camera_rays)
    rays.clear();
  impl_->pending = {};
  impl_->pending_store_s = 0.0;
  impl_->model->reset();
  impl_->poses = {};
  impl_->rays.clear();
}

}  // namespace papertrack::tracking
