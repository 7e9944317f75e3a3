#include "papertrack/sim/synthetic_camera.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace papertrack::sim {

FrameEffects typical_camera_effects() {
  FrameEffects effects;
  effects.blur_sigma_px = 0.7;
  effects.noise_sigma_grey = 2.0;
  effects.illumination = {1.5, 30.0};
  return effects;
}

std::uint32_t synthetic_frame_seed(std::uint32_t seed, const std::string& camera_id,
                                   std::int64_t frame) {
  // FNV-1a over the id, then a 64-bit finaliser (splitmix64) over everything.
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : camera_id)
    h = (h ^ c) * 1099511628211ull;
  std::uint64_t x = h ^ (static_cast<std::uint64_t>(seed) << 32) ^
                    (static_cast<std::uint64_t>(frame) * 0x9e3779b97f4a7c15ull);
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  x ^= x >> 31;
  return static_cast<std::uint32_t>(x ^ (x >> 32));
}

namespace {

MeshRenderer renderer_for(const markers::SheetLayout& layout, const RenderOptions& options,
                          std::optional<MeshRenderer>& given) {
  if (!given) return MeshRenderer(layout, options);
  const markers::SheetSpec& a = given->sheet();
  const markers::SheetSpec& b = layout.spec();
  if (std::abs(a.width_mm - b.width_mm) > 1e-6 || std::abs(a.height_mm - b.height_mm) > 1e-6 ||
      a.cols != b.cols || a.rows != b.rows) {
    throw camera::FrameSourceError(
        "synthetic: the renderer was built for another sheet than the layout's");
  }
  return std::move(*given);
}

double rate_of(const SyntheticCameraOptions& options, const geometry::PinholeCamera& camera) {
  if (!std::isfinite(options.rate_hz) || options.rate_hz < 0) {
    throw camera::FrameSourceError("synthetic: the frame rate must be finite and >= 0");
  }
  const double rate = options.rate_hz > 0 ? options.rate_hz : camera.frame_rate_hz();
  if (!(rate > 0)) {
    throw camera::FrameSourceError("synthetic: camera " + camera.id() +
                                   " states no frame rate; give one (rate_hz)");
  }
  if (options.frame_count < 0) {
    throw camera::FrameSourceError("synthetic: the frame count must be >= 0");
  }
  return rate;
}

}  // namespace

SyntheticCameraSource::SyntheticCameraSource(std::shared_ptr<const Scenario> scenario,
                                             markers::SheetLayout layout,
                                             geometry::PinholeCamera camera,
                                             SyntheticCameraOptions options,
                                             std::optional<MeshRenderer> renderer)
    : SyntheticCameraSource(
          [scenario](double t_s) -> std::optional<WorldState> { return scenario->at(t_s); },
          scenario ? scenario->name() : std::string(), std::move(layout), std::move(camera),
          std::move(options), std::move(renderer)) {
  if (!scenario) throw camera::FrameSourceError("synthetic: no scenario");
  timed_feed_ = true;
}

SyntheticCameraSource::SyntheticCameraSource(WorldFeed feed, std::string feed_name,
                                             markers::SheetLayout layout,
                                             geometry::PinholeCamera camera,
                                             SyntheticCameraOptions options,
                                             std::optional<MeshRenderer> renderer)
    : feed_(std::move(feed)),
      feed_name_(std::move(feed_name)),
      layout_(std::move(layout)),
      camera_(std::move(camera)),
      options_(std::move(options)),
      renderer_(renderer_for(layout_, options_.render, renderer)),
      rate_hz_(rate_of(options_, camera_)),
      pacer_(rate_hz_) {
  if (!feed_) throw camera::FrameSourceError("synthetic: no world feed");
}

Exposure plan_exposure(const WorldFeed* feed, double t_s, const WorldState& middle,
                       const geometry::PinholeCamera& camera, const FrameEffects& base) {
  Exposure e;
  e.effects = base;
  const geometry::CameraOptics& optics = camera.optics();
  // Focus: the sheet's mean depth along the optical axis.
  const Eigen::Matrix3d r = camera.camera_T_world().linear();
  const Eigen::Vector3d t = camera.camera_T_world().translation();
  double depth_sum = 0;
  int depth_count = 0;
  for (const Eigen::Vector3d& p : middle.sheet.nodes_m) {
    const double z = (r * p + t).z();
    if (z > 0) depth_sum += z, ++depth_count;
  }
  if (depth_count > 0)
    e.effects.defocus_radius_px =
        std::max(base.defocus_radius_px, camera.defocus_radius_px(depth_sum / depth_count));
  // Motion: image displacement of the sheet's nodes over the exposure.
  const double half = 0.5 * optics.exposure_s;
  std::optional<WorldState> first, last;
  if (half > 0 && feed) first = (*feed)(t_s - half), last = (*feed)(t_s + half);
  Eigen::Vector2d mean_motion = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> motions;
  if (first && last && first->sheet.nodes_m.size() == middle.sheet.nodes_m.size() &&
      last->sheet.nodes_m.size() == middle.sheet.nodes_m.size()) {
    for (std::size_t i = 0; i < middle.sheet.nodes_m.size(); i += 3) {
      const auto a = camera.project(first->sheet.nodes_m[i]);
      const auto b = camera.project(last->sheet.nodes_m[i]);
      if (a && b) motions.push_back(*b - *a), mean_motion += motions.back();
    }
    if (!motions.empty()) mean_motion /= static_cast<double>(motions.size());
  }
  double spread = 0;  // how far the motion is from one image-space vector for the whole sheet
  for (const Eigen::Vector2d& m : motions)
    spread = std::max(spread, (m - mean_motion).norm());
  // A motion that is nearly one vector is the renderer's motion kernel, one render; otherwise
  // sub-frames of at most 1 px of deviation each, smeared along their share of the mean.
  constexpr double kMaxSubFrameSpreadPx = 1.0;
  constexpr int kMaxSubFrames = 8;
  const int count = spread < kMaxSubFrameSpreadPx
                        ? 1
                        : std::clamp(static_cast<int>(std::ceil(spread / kMaxSubFrameSpreadPx)), 2,
                                     kMaxSubFrames);
  if (mean_motion.norm() > 0.05)
    e.effects.motion_blur_px = base.motion_blur_px + mean_motion / count;
  for (int q = 0; q < count; ++q) {
    const double at = t_s + optics.exposure_s * ((q + 0.5) / count - 0.5);
    std::optional<WorldState> w = count == 1 ? std::optional<WorldState>(middle) : (*feed)(at);
    e.sub_frames.push_back(w ? std::move(*w) : middle);
  }
  return e;
}

Exposure plan_live_exposure(RecentWorld& recent, const WorldState& now,
                            const geometry::PinholeCamera& camera, const FrameEffects& base) {
  recent.push(now);
  const WorldFeed motion = [&recent](double t_s) { return recent.at(t_s); };
  return plan_exposure(recent.has_motion() ? &motion : nullptr, now.time_s, now, camera, base);
}

std::optional<camera::Frame> SyntheticCameraSource::next() {
  if (options_.frame_count > 0 && next_frame_ >= options_.frame_count) return std::nullopt;
  const std::int64_t k = next_frame_;
  if (options_.paced) pacer_.wait_until_due(k);
  std::optional<WorldState> world = feed_(static_cast<double>(k) / rate_hz_);
  if (!world) return std::nullopt;
  camera::Frame frame;
  frame.grey = free_frame_buffer();
  try {
    const std::uint32_t seed = synthetic_frame_seed(options_.seed, camera_.id(), k);
    if (options_.exposure) {
      // A scenario is known at any time; a live feed's motion is what its last two states show.
      const Exposure exposure =
          timed_feed_ ? plan_exposure(&feed_, static_cast<double>(k) / rate_hz_, *world, camera_,
                                      options_.effects)
          : options_.live_motion
              ? plan_live_exposure(recent_, *world, camera_, options_.effects)
              : plan_exposure(nullptr, world->time_s, *world, camera_, options_.effects);
      renderer_.render_exposure(exposure.sub_frames, camera_, exposure.effects, seed, frame.grey);
    } else {
      renderer_.render(*world, camera_, options_.effects, seed, frame.grey);
    }
    if (options_.with_truth)
      last_truth_ = compute_ground_truth(*world, layout_, {camera_}, options_.truth);
  } catch (const std::invalid_argument& e) {
    throw camera::FrameSourceError("synthetic:" + feed_name_ + ": frame " + std::to_string(k) +
                                   ": " + e.what());
  }
  frame.frame_number = k;
  // The frame exists once rendered, as a device's buffer is read out; its capture time is the
  // middle of the exposure that ended then, the instant the world was rendered at.
  frame.capture_time_s =
      camera::steady_clock_s() - (options_.exposure ? 0.5 * camera_.optics().exposure_s : 0.0);
  frame.stream_time_s = world->time_s;
  frame.camera_id = camera_.id();
  last_world_ = std::move(world);
  ++next_frame_;
  return frame;
}

cv::Mat SyntheticCameraSource::free_frame_buffer() {
  // A buffer that only the pool holds (its frame was dropped) is free: no frame shows it any
  // more. cv::Mat counts its holders atomically, and nobody else can take a new one of it.
  for (const cv::Mat& buffer : frame_buffers_)
    if (buffer.u != nullptr && CV_XADD(&buffer.u->refcount, 0) == 1) return buffer;
  frame_buffers_.emplace_back(camera_.height_px(), camera_.width_px(), CV_8UC1);
  return frame_buffers_.back();
}

std::string SyntheticCameraSource::describe() const {
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g Hz", rate_hz_);
  return "synthetic:" + feed_name_ + " (camera " + camera_.id() + ", " +
         std::to_string(camera_.width_px()) + "x" + std::to_string(camera_.height_px()) + ", " +
         rate + ", seed " + std::to_string(options_.seed) + ", " +
         (options_.paced ? "paced" : "unpaced") + ")";
}

}  // namespace papertrack::sim
