#include "papertrack/tracking/modeller.hpp"

#include <algorithm>
#include <chrono>

#include "papertrack/text/natural_order.hpp"

namespace papertrack::tracking {

bool same_calibration(const geometry::PinholeCamera& a, const geometry::PinholeCamera& b) {
  const auto &x = a.intrinsics(), &y = b.intrinsics();
  const auto &dx = x.distortion, &dy = y.distortion;
  return x.width_px == y.width_px && x.height_px == y.height_px && x.fx == y.fx && x.fy == y.fy &&
         x.cx == y.cx && x.cy == y.cy && x.skew == y.skew && dx.k1 == dy.k1 && dx.k2 == dy.k2 &&
         dx.p1 == dy.p1 && dx.p2 == dy.p2 && dx.k3 == dy.k3 &&
         a.world_T_camera().matrix() == b.world_T_camera().matrix() &&
         a.frame_rate_hz() == b.frame_rate_hz();
}

Modeller::Modeller(markers::SheetLayout layout, TrackerOptions options,
                   std::size_t max_frames_per_update)
    : layout_(std::move(layout)), options_(options), max_frames_(max_frames_per_update) {}

void Modeller::use_rig(const geometry::CameraRig& rig) {
  fixed_ = true;
  cameras_.clear();
  for (const auto& c : rig.cameras())
    cameras_.emplace(c.id(), c);
  rebuild();
}

bool Modeller::on_camera(const geometry::PinholeCamera& camera) {
  if (fixed_) return false;
  const auto known = cameras_.find(camera.id());
  if (known != cameras_.end() && same_calibration(known->second, camera)) return false;
  cameras_.insert_or_assign(camera.id(), camera);
  dirty_ = true;
  return true;
}

std::optional<std::size_t> Modeller::camera_index(std::string_view camera_id) {
  rebuild_if_needed();
  if (!tracker_) return std::nullopt;
  const auto it = index_.find(camera_id);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

const std::vector<std::string>& Modeller::camera_ids() {
  rebuild_if_needed();
  return ids_;
}

bool Modeller::on_frame(const FrameId& frame, std::size_t camera_index,
                        std::span<const estimation::MarkerPixels> markers) {
  if (!tracker_ || camera_index >= ids_.size()) return false;
  ++stores_;
  if (!tracker_->store(camera_index, static_cast<double>(frame.capture_time_ns) * 1e-9, markers))
    return false;
  const auto [it, added] = pending_.try_emplace(camera_index, frame);
  if (!added) {
    it->second = frame;
    ++superseded_;
  }
  return true;
}

const models::PaperState* Modeller::update() {
  if (!tracker_ || stores_ == 0) return nullptr;
  const models::PaperState& state = tracker_->update();
  confidence_ = models::node_confidence(state, layout_);
  frames_.clear();
  for (auto& [index, frame] : pending_)
    frames_.push_back(std::move(frame));
  pending_.clear();
  if (frames_.size() > max_frames_) {
    std::sort(frames_.begin(), frames_.end(),
              [](const auto& a, const auto& b) { return a.capture_time_ns > b.capture_time_ns; });
    frames_.resize(max_frames_);
  }
  deliveries_ += stores_;
  stores_ = 0;
  ++updates_;
  update_s_ += tracker_->last_timing().total_s;
  estimation_s_ += tracker_->last_timing().estimation_s;
  return &state;
}

std::pair<double, double> Modeller::take_mean_update_ms() {
  const double n = static_cast<double>(updates_ - reported_);
  const std::pair<double, double> mean =
      n > 0 ? std::pair(update_s_ * 1e3 / n, estimation_s_ * 1e3 / n) : std::pair(0.0, 0.0);
  update_s_ = estimation_s_ = 0;
  reported_ = updates_;
  return mean;
}

void Modeller::rebuild_if_needed() {
  if (dirty_) rebuild();
}

void Modeller::rebuild() {
  std::vector<std::string> ids;
  for (const auto& [id, camera] : cameras_)
    ids.push_back(id);
  std::sort(ids.begin(), ids.end(), text::natural_less);
  std::vector<geometry::PinholeCamera> cameras;
  index_.clear();
  for (const auto& id : ids) {
    index_[id] = cameras.size();
    cameras.push_back(cameras_.at(id));
  }
  const auto start = std::chrono::steady_clock::now();
  tracker_.emplace(std::move(cameras), layout_, options_);
  last_build_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ids_ = std::move(ids);
  ++rebuilds_;
  dirty_ = false;
  // Frames stored in the old tracker (a calibration arrived mid-batch) went with it, and their
  // camera indices may have changed: none of them will be modelled.
  pending_.clear();
  stores_ = 0;
}

}  // namespace papertrack::tracking
