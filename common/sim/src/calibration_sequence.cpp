#include "papertrack/sim/calibration_sequence.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "papertrack/sim/hash.hpp"

namespace papertrack::sim {
namespace {

// Uniform draws in [0, 1) from the hash of (seed, stream, counter).
class Draws {
 public:
  Draws(std::uint32_t seed, std::uint32_t stream)
      : seed_(detail::mix32(seed ^ (stream * 0x9e3779b9U))) {}
  double uniform() {
    const std::uint32_t x = detail::mix32(seed_ + 0x632be5abU * ++counter_);
    return static_cast<double>(x) / 4294967296.0;
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint32_t seed_;
  std::uint32_t counter_ = 0;
};

Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& v) {
  const Eigen::Vector3d a =
      std::abs(v.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return v.cross(a).normalized();
}

}  // namespace

geometry::Pose3 world_T_sheet(const SheetPlacement& placement) {
  geometry::Pose3 pose = geometry::Pose3::Identity();
  pose.linear().col(0) = placement.x_axis;
  pose.linear().col(1) = placement.y_axis;
  pose.linear().col(2) = placement.x_axis.cross(placement.y_axis);
  pose.translation() = placement.origin_m;
  return pose;
}

std::vector<SheetPlacement> calibration_placements(
    const std::vector<geometry::PinholeCamera>& cameras, double width_mm, double height_mm,
    std::uint32_t seed, const CalibrationPosesOptions& options) {
  if (cameras.empty()) throw std::invalid_argument("calibration_placements: no cameras");
  if (options.poses < 0 || !(options.min_height_m < options.max_height_m) ||
      !(options.min_tilt_deg <= options.max_tilt_deg) || !(width_mm > 0) || !(height_mm > 0))
    throw std::invalid_argument("calibration_placements: bad options");
  std::vector<SheetPlacement> out;
  if (options.table_frame)
    out.push_back(table_placement(width_mm, height_mm, 0.0, 0.0, std::numbers::pi / 2,
                                  markers::Face::kFront, 0.0));
  Draws draws(seed, 1);
  const double corners[4][2] = {{0, 0}, {width_mm, 0}, {0, height_mm}, {width_mm, height_mm}};
  for (int k = 0; k < options.poses; ++k) {
    const geometry::PinholeCamera& camera = cameras[static_cast<std::size_t>(k) % cameras.size()];
    bool found = false;
    for (int attempt = 0; attempt < 10000 && !found; ++attempt) {
      const Eigen::Vector2d pixel(
          draws.uniform(options.min_pixel, options.max_pixel) * camera.width_px(),
          draws.uniform(options.min_pixel, options.max_pixel) * camera.height_px());
      const geometry::Ray3 ray = camera.back_project(pixel);
      if (ray.direction.z() > -0.2) continue;  // must come down to the table
      const double height = draws.uniform(options.min_height_m, options.max_height_m);
      const double s = (height - ray.origin.z()) / ray.direction.z();
      if (s <= 0) continue;
      const Eigen::Vector3d centre = ray.at(s);
      // Facing the camera: the front normal points back along the ray, then tilted.
      const Eigen::Vector3d facing = -ray.direction;
      const Eigen::Vector3d u = any_perpendicular(facing);
      const double axis_angle = draws.uniform(0, 2 * std::numbers::pi);
      const Eigen::Vector3d axis = Eigen::AngleAxisd(axis_angle, facing) * u;
      const double tilt =
          draws.uniform(options.min_tilt_deg, options.max_tilt_deg) * std::numbers::pi / 180;
      const Eigen::Vector3d normal = Eigen::AngleAxisd(tilt, axis) * facing;
      if (normal.z() < 0.2) continue;  // a board held face up, towards the rig
      const double turn = draws.uniform(0, 2 * std::numbers::pi);
      const Eigen::Vector3d x_axis = Eigen::AngleAxisd(turn, normal) * any_perpendicular(normal);
      // front normal = -(x cross y), so y = x cross normal.
      const Eigen::Vector3d y_axis = x_axis.cross(normal);
      SheetPlacement p;
      p.x_axis = x_axis;
      p.y_axis = y_axis;
      p.origin_m = centre - 1e-3 * (0.5 * width_mm * x_axis + 0.5 * height_mm * y_axis);
      bool above = true;
      int seen = 0;
      for (const auto& c : corners) {
        const Eigen::Vector3d q = p.point_m(c[0], c[1]);
        above = above && q.z() > 0.01;
        seen += camera.sees(q, 5.0) ? 1 : 0;
      }
      if (above && seen >= options.min_corners_seen && camera.sees(centre)) {
        out.push_back(p);
        found = true;
      }
    }
    if (!found)
      throw std::runtime_error("calibration_placements: no pose of the sheet that camera " +
                               camera.id() + " sees whole");
  }
  return out;
}

WorldState flat_sheet_world(const SheetPlacement& placement, double width_mm, double height_mm,
                            double time_s) {
  WorldState state;
  state.time_s = time_s;
  state.sheet = flat_mesh(width_mm, height_mm, 5, 5, placement);
  return state;
}

geometry::CameraRig random_rig(std::uint32_t seed, int cameras) {
  if (cameras < 1) throw std::invalid_argument("random_rig: no cameras");
  Draws draws(seed, 2);
  std::vector<geometry::PinholeCamera> out;
  const int sizes[3][2] = {{1280, 960}, {1024, 768}, {1600, 1200}};
  for (int c = 0; c < cameras; ++c) {
    const int* size = sizes[static_cast<int>(draws.uniform() * 3) % 3];
    geometry::CameraIntrinsics k;
    k.width_px = size[0];
    k.height_px = size[1];
    k.fx = draws.uniform(0.8, 1.3) * k.width_px;
    k.fy = k.fx * draws.uniform(0.997, 1.003);
    k.cx = 0.5 * (k.width_px - 1) + draws.uniform(-20, 20);
    k.cy = 0.5 * (k.height_px - 1) + draws.uniform(-20, 20);
    k.distortion = {draws.uniform(-0.30, -0.12), draws.uniform(0.05, 0.15),
                    draws.uniform(-1e-3, 1e-3), draws.uniform(-1e-3, 1e-3),
                    draws.uniform(-0.03, 0.01)};
    // Around the table, looking in and down at its middle.
    const double azimuth = 2 * std::numbers::pi * (c + draws.uniform(-0.15, 0.15)) / cameras;
    const double radius = c == 0 ? draws.uniform(0.0, 0.1) : draws.uniform(0.1, 0.4);
    const Eigen::Vector3d position(radius * std::cos(azimuth), radius * std::sin(azimuth),
                                   draws.uniform(0.65, 1.0));
    const double tilt =
        (c == 0 ? draws.uniform(0, 10) : draws.uniform(10, 35)) * std::numbers::pi / 180;
    const Eigen::Vector3d ground(position.x(), position.y(), 0);
    Eigen::Vector3d inwards = -ground;
    if (inwards.norm() < 1e-3) inwards = Eigen::Vector3d::UnitX();
    inwards.normalize();
    const Eigen::Vector3d target =
        ground + position.z() * std::tan(tilt) * inwards +
        Eigen::Vector3d(draws.uniform(-0.05, 0.05), draws.uniform(-0.05, 0.05), 0);
    const Eigen::Vector3d up = tilt > 0.05 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY();
    out.emplace_back("cam" + std::to_string(c), k, geometry::look_at(position, target, up), 15.0);
  }
  return geometry::CameraRig(std::move(out));
}

}  // namespace papertrack::sim
