#include "papertrack/sim/synthetic_camera.hpp"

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

std::optional<camera::Frame> SyntheticCameraSource::next() {
  if (options_.frame_count > 0 && next_frame_ >= options_.frame_count) return std::nullopt;
  const std::int64_t k = next_frame_;
  if (options_.paced) pacer_.wait_until_due(k);
  std::optional<WorldState> world = feed_(static_cast<double>(k) / rate_hz_);
  if (!world) return std::nullopt;
  camera::Frame frame;
  try {
    frame.grey = renderer_.render(*world, camera_, options_.effects,
                                  synthetic_frame_seed(options_.seed, camera_.id(), k));
    if (options_.with_truth)
      last_truth_ = compute_ground_truth(*world, layout_, {camera_}, options_.truth);
  } catch (const std::invalid_argument& e) {
    throw camera::FrameSourceError("synthetic:" + feed_name_ + ": frame " + std::to_string(k) +
                                   ": " + e.what());
  }
  frame.frame_number = k;
  // The frame exists once rendered, as a device's buffer is stamped when it is read out.
  frame.capture_time_s = camera::steady_clock_s();
  frame.stream_time_s = world->time_s;
  frame.camera_id = camera_.id();
  last_world_ = std::move(world);
  ++next_frame_;
  return frame;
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
