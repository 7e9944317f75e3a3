#include <cmath>
#include <stdexcept>
#include <string>

#include "mesh_render_internal.hpp"

namespace papertrack::sim::detail {

namespace {

bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

}  // namespace

void check_options(const RenderOptions& o) {
  if (!(o.texture_dpi > 0) || !std::isfinite(o.texture_dpi))
    throw std::invalid_argument("MeshRenderer: texture_dpi must be a positive number");
  if (!(o.max_cell_mm >= 0.5) || !std::isfinite(o.max_cell_mm))
    throw std::invalid_argument("MeshRenderer: max_cell_mm must be a number >= 0.5");
  if (o.edge_samples_per_axis < 1 || o.edge_samples_per_axis > 16)
    throw std::invalid_argument("MeshRenderer: edge_samples_per_axis must be in 1..16");
  if (!std::isfinite(o.paper_white_grey) || !std::isfinite(o.ink_grey))
    throw std::invalid_argument("MeshRenderer: grey levels must be finite");
  if (o.max_cached_cameras < 1)
    throw std::invalid_argument("MeshRenderer: max_cached_cameras must be >= 1");
}

void check_effects(const FrameEffects& e) {
  if (!finite(e.light_direction_world) || !(e.light_direction_world.norm() > 0))
    throw std::invalid_argument("MeshRenderer: the light direction must be finite and non-zero");
  if (!(e.ambient > 0 && e.ambient <= 1))
    throw std::invalid_argument("MeshRenderer: ambient must be in (0, 1]");
  if (!(e.illumination.ratio >= 1.0) || !std::isfinite(e.illumination.ratio) ||
      !std::isfinite(e.illumination.direction_deg))
    throw std::invalid_argument(
        "MeshRenderer: the illumination ratio must be a finite number >= 1");
  if (!(e.blur_sigma_px >= 0) || e.blur_sigma_px > 50)
    throw std::invalid_argument("MeshRenderer: blur_sigma_px must be in [0, 50]");
  if (!e.motion_blur_px.allFinite() || e.motion_blur_px.norm() > 200)
    throw std::invalid_argument("MeshRenderer: motion_blur_px must be finite and at most 200 px");
  if (!(e.defocus_radius_px >= 0) || e.defocus_radius_px > 50)
    throw std::invalid_argument("MeshRenderer: defocus_radius_px must be in [0, 50]");
  if (!(e.noise_sigma_grey >= 0) || !std::isfinite(e.noise_sigma_grey) ||
      !(e.shot_noise_gain >= 0) || !std::isfinite(e.shot_noise_gain))
    throw std::invalid_argument("MeshRenderer: noise levels must be finite and >= 0");
}

void check_world(const WorldState& world, const markers::SheetSpec& spec) {
  const SheetMesh& m = world.sheet;
  if (std::abs(m.width_mm - spec.width_mm) > 1e-6 || std::abs(m.height_mm - spec.height_mm) > 1e-6)
    throw std::invalid_argument("MeshRenderer: the world's sheet is " + std::to_string(m.width_mm) +
                                " x " + std::to_string(m.height_mm) + " mm but the layout's is " +
                                std::to_string(spec.width_mm) + " x " +
                                std::to_string(spec.height_mm) + " mm");
  if (m.cols < 2 || m.rows < 2 || m.nodes_m.size() != static_cast<std::size_t>(m.cols) * m.rows)
    throw std::invalid_argument(
        "MeshRenderer: the sheet mesh needs cols, rows >= 2 and cols * rows nodes");
  for (const auto& p : m.nodes_m)
    if (!finite(p)) throw std::invalid_argument("MeshRenderer: a sheet node is not finite");
  if (!std::isfinite(world.table_grey))
    throw std::invalid_argument("MeshRenderer: the table grey is not finite");
  for (const auto& hand : world.hands) {
    if (!std::isfinite(hand.grey))
      throw std::invalid_argument("MeshRenderer: a hand's grey is not finite");
    for (const auto& c : hand.parts)
      if (!finite(c.a_m) || !finite(c.b_m) || !(c.radius_m > 0) || !std::isfinite(c.radius_m))
        throw std::invalid_argument("MeshRenderer: a capsule needs finite ends and a radius > 0");
  }
}

}  // namespace papertrack::sim::detail
