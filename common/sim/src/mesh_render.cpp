#include "papertrack/sim/mesh_render.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "mesh_render_internal.hpp"
#include "papertrack/markers/sheet_render.hpp"
#include "sensor_noise.hpp"

// The pipeline of one frame; the stages live in mesh_render_*.cpp (mesh_render_internal.hpp).

namespace papertrack::sim {

using detail::BoxTexture;

// ---------------------------------------------------------------------------------------------

MeshRenderer::MeshRenderer(const markers::SheetLayout& layout, RenderOptions options)
    : options_(options), scratch_(std::make_unique<Scratch>()) {
  detail::check_options(options_);
  auto textures = std::make_shared<Textures>();
  textures->spec = layout.spec();
  const cv::Size size = markers::face_image_size(layout.spec(), options_.texture_dpi);
  if (static_cast<std::int64_t>(size.width) * size.height > BoxTexture::kMaxTexels)
    throw std::invalid_argument(
        "MeshRenderer: the face textures would exceed 16 million texels at " +
        std::to_string(options_.texture_dpi) + " dpi; lower texture_dpi");
  textures->texels_per_mm = options_.texture_dpi / 25.4;
  textures->front =
      BoxTexture(markers::render_face(layout, markers::Face::kFront, options_.texture_dpi));
  textures->back =
      BoxTexture(markers::render_face(layout, markers::Face::kBack, options_.texture_dpi));
  textures_ = std::move(textures);
}

MeshRenderer::MeshRenderer(const MeshRenderer& other)
    : options_(other.options_),
      textures_(other.textures_),
      rays_(other.rays_),
      scratch_(std::make_unique<Scratch>()),
      stats_(other.stats_) {}
MeshRenderer& MeshRenderer::operator=(const MeshRenderer& other) {
  if (this != &other) {
    options_ = other.options_;
    textures_ = other.textures_;
    rays_ = other.rays_;
    scratch_ = std::make_unique<Scratch>();
    stats_ = other.stats_;
  }
  return *this;
}
MeshRenderer::MeshRenderer(MeshRenderer&&) noexcept = default;
MeshRenderer& MeshRenderer::operator=(MeshRenderer&&) noexcept = default;
MeshRenderer::~MeshRenderer() = default;

const markers::SheetSpec& MeshRenderer::sheet() const {
  return textures_->spec;
}

const MeshRenderer::RayTable& MeshRenderer::rays_for(const geometry::PinholeCamera& camera) {
  for (std::size_t i = 0; i < rays_.size(); ++i)
    if (rays_[i]->matches(camera.intrinsics())) {
      std::rotate(rays_.begin() + static_cast<std::ptrdiff_t>(i),
                  rays_.begin() + static_cast<std::ptrdiff_t>(i) + 1, rays_.end());
      return *rays_.back();
    }
  if (static_cast<int>(rays_.size()) >= options_.max_cached_cameras) rays_.erase(rays_.begin());
  rays_.push_back(std::make_shared<const RayTable>(camera));
  return *rays_.back();
}

cv::Mat MeshRenderer::render(const WorldState& world, const geometry::PinholeCamera& camera,
                             const FrameEffects& effects, std::uint32_t seed) {
  cv::Mat out;
  render_impl<std::uint8_t>(world, camera, effects, seed, out);
  return out;
}

void MeshRenderer::render(const WorldState& world, const geometry::PinholeCamera& camera,
                          const FrameEffects& effects, std::uint32_t seed, cv::Mat& out) {
  render_impl<std::uint8_t>(world, camera, effects, seed, out);
}

cv::Mat MeshRenderer::render_f32(const WorldState& world, const geometry::PinholeCamera& camera,
                                 const FrameEffects& effects, std::uint32_t seed) {
  cv::Mat out;
  render_impl<float>(world, camera, effects, seed, out);
  return out;
}

cv::Mat MeshRenderer::render_exposure(std::span<const WorldState> sub_frames,
                                      const geometry::PinholeCamera& camera,
                                      const FrameEffects& effects, std::uint32_t seed) {
  cv::Mat out;
  render_exposure(sub_frames, camera, effects, seed, out);
  return out;
}

void MeshRenderer::render_exposure(std::span<const WorldState> sub_frames,
                                   const geometry::PinholeCamera& camera,
                                   const FrameEffects& effects, std::uint32_t seed, cv::Mat& out) {
  if (sub_frames.empty())
    throw std::invalid_argument("MeshRenderer: an exposure needs at least one sub-frame");
  if (sub_frames.size() == 1) return render(sub_frames.front(), camera, effects, seed, out);
  FrameEffects quiet = effects;
  quiet.noise_sigma_grey = 0;
  quiet.shot_noise_gain = 0;
  if (!scratch_) scratch_ = std::make_unique<Scratch>();  // moved from
  cv::Mat& sum = scratch_->exposure_sum;
  cv::Mat& sub_frame = scratch_->sub_frame;
  render_impl<float>(sub_frames.front(), camera, quiet, seed, sum);
  for (std::size_t i = 1; i < sub_frames.size(); ++i) {
    render_impl<float>(sub_frames[i], camera, quiet, seed, sub_frame);
    sum += sub_frame;
  }
  sum *= 1.0 / static_cast<double>(sub_frames.size());
  // The sensor integrates the light of the whole exposure: its noise comes once.
  out.create(sum.size(), CV_8UC1);
  const std::uint32_t key = detail::noise_key(seed);
  const float read2 = static_cast<float>(effects.noise_sigma_grey * effects.noise_sigma_grey);
  const float shot = static_cast<float>(effects.shot_noise_gain);
  for (int y = 0; y < sum.rows; ++y)
    detail::add_noise_row(sum.ptr<float>(y), sum.cols, key,
                          static_cast<std::uint32_t>(y) * static_cast<std::uint32_t>(sum.cols),
                          read2, shot, out.ptr<std::uint8_t>(y));
}

template <class Out>
void MeshRenderer::render_impl(const WorldState& world, const geometry::PinholeCamera& camera,
                               const FrameEffects& effects, std::uint32_t seed, cv::Mat& out) {
  detail::check_world(world, textures_->spec);
  detail::check_effects(effects);
  const RayTable& rays = rays_for(camera);
  if (!scratch_) scratch_ = std::make_unique<Scratch>();  // moved from
  Scratch& s = *scratch_;
  const cv::Size size(camera.width_px(), camera.height_px());
  s.ensure(size);
  stats_ = {};

  detail::Frame f(*textures_, rays, options_, camera, s, stats_);
  f.size = size;
  f.image = cv::Rect(0, 0, size.width, size.height);
  f.R = camera.camera_T_world().linear();
  f.T = camera.camera_T_world().translation();
  f.camera_world = camera.position_world();
  f.up = f.R.col(2);
  f.shading.ambient = effects.ambient;
  const Eigen::Vector3d light = effects.light_direction_world.normalized();
  f.shading.light_camera = f.R * light;
  f.shading.norm = 1.0 / (effects.ambient + (1 - effects.ambient) * std::max(0.0, light.z()));
  f.max_radius = camera.max_monotonic_radius();
  f.pixel_angle = 1.0 / std::sqrt(camera.intrinsics().fx * camera.intrinsics().fy);
  f.pixel_angle_bound = 1.2 / std::min(camera.intrinsics().fx, camera.intrinsics().fy);
  f.table_grey = static_cast<float>(world.table_grey);
  f.ink = static_cast<float>(options_.ink_grey);
  f.ink_per_level = static_cast<float>((options_.paper_white_grey - options_.ink_grey) / 255.0);
  detail::illumination_gains(effects.illumination, size, s.column_gain, s.row_gain);

  detail::build_vertices(f, world.sheet);
  detail::setup_triangles(f);
  detail::setup_capsules(f, world);

  // The scene box is rendered and blurred; the buffer box around it adds the blur's support
  // (table). Outside the scene box the frame is the table.
  const double sigma = effects.blur_sigma_px;
  const double motion = effects.motion_blur_px.norm();
  const double defocus = effects.defocus_radius_px >= 0.1 ? effects.defocus_radius_px : 0.0;
  int blur_radius = 0;
  if (motion > 1e-3 || defocus > 0)
    blur_radius = point_spread_radius_px(
        sigma, {effects.motion_blur_px.x(), effects.motion_blur_px.y()}, defocus);
  else if (sigma > 0)
    blur_radius = ((cvRound(sigma * 8 + 1) | 1) - 1) / 2;  // OpenCV's own size for CV_32F
  const auto grown = [&](const cv::Rect& r, int by) {
    return cv::Rect(r.x - by, r.y - by, r.width + 2 * by, r.height + 2 * by) & f.image;
  };
  const cv::Rect scene =
      f.geometry_box.empty() ? cv::Rect() : grown(f.geometry_box, 1 + blur_radius);
  f.buffer = scene.empty() ? cv::Rect() : grown(scene, blur_radius);
  stats_.scene_box = scene;

  cv::Mat blurred;
  if (!scene.empty()) {
    detail::clear_buffers(f);
    detail::draw_capsules(f);
    detail::draw_sheet(f);
    detail::collect_edges(f);
    detail::resample_edges(f);
    detail::blend_capsule_outlines(f);
    for (const auto& e : s.edges)
      s.flag.ptr<std::uint8_t>(e.y)[e.x] = 0;
    blurred = detail::blur(f, effects, scene, blur_radius);
  }

  // The sensor: noise on every pixel, then rounding (for 8-bit output).
  out.create(size, cv::DataType<Out>::type);
  const std::uint32_t key = detail::noise_key(seed);
  const float read2 = static_cast<float>(effects.noise_sigma_grey * effects.noise_sigma_grey);
  const float shot = static_cast<float>(effects.shot_noise_gain);
  s.row.resize(size.width);
  for (int y = 0; y < size.height; ++y) {
    const float row_gain = s.row_gain[y] * f.table_grey;
    for (int x = 0; x < size.width; ++x)
      s.row[x] = row_gain * s.column_gain[x];
    if (!scene.empty() && y >= scene.y && y < scene.y + scene.height) {
      const float* src = blurred.ptr<float>(y - scene.y);
      std::copy(src, src + scene.width, s.row.begin() + scene.x);
    }
    detail::add_noise_row(s.row.data(), size.width, key,
                          static_cast<std::uint32_t>(y) * static_cast<std::uint32_t>(size.width),
                          read2, shot, out.ptr<Out>(y));
  }
}

}  // namespace papertrack::sim
