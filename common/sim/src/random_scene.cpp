#include "papertrack/sim/random_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "papertrack/sim/sheet_shapes.hpp"
#include "world_random.hpp"

namespace papertrack::sim {
namespace {

constexpr double kMaxTurnRad = 2.6;  // ~150 degrees: beyond, the sheet rolls over itself

double radians(double deg) {
  return deg * std::numbers::pi / 180.0;
}

}  // namespace

std::string_view to_string(RandomBend bend) {
  switch (bend) {
    case RandomBend::kFlat:
      return "flat";
    case RandomBend::kTrough:
      return "trough";
    case RandomBend::kArch:
      return "arch";
    case RandomBend::kCurl:
      return "curl";
    case RandomBend::kDoubleCurl:
      return "double_curl";
    case RandomBend::kSBend:
      return "s_bend";
    case RandomBend::kFold:
      return "fold";
    case RandomBend::kCornerFold:
      return "corner_fold";
  }
  return "?";
}

std::string RandomScene::description() const {
  char line[160];
  std::snprintf(line, sizeof line, "seed %u: %s, radius %.0f mm, across %.0f deg, %s up", seed,
                std::string(to_string(bend)).c_str(), radius_mm,
                across_angle_rad * 180.0 / std::numbers::pi,
                face_up == markers::Face::kFront ? "front" : "back");
  return line;
}

RandomScene random_scene(std::uint32_t seed, const RandomSceneOptions& o) {
  if (!(o.paper_width_mm > 0) || !(o.paper_height_mm > 0) || !(o.node_spacing_mm > 0))
    throw std::invalid_argument("random_scene: paper size and node spacing must be > 0");
  if (!(o.min_radius_mm > 0) || !(o.min_radius_mm <= o.max_radius_mm))
    throw std::invalid_argument("random_scene: need 0 < min_radius_mm <= max_radius_mm");
  if (!(o.workspace.x_min_m < o.workspace.x_max_m) || !(o.workspace.y_min_m < o.workspace.y_max_m))
    throw std::invalid_argument("random_scene: the workspace is empty");
  detail::WorldRandom rng(seed, "random_scene");
  const double w = o.paper_width_mm, h = o.paper_height_mm;
  RandomScene scene;
  scene.seed = seed;
  scene.bend = static_cast<RandomBend>(rng.index(8));
  scene.face_up = rng.coin() ? markers::Face::kFront : markers::Face::kBack;
  const detail::TablePose pose = detail::random_table_pose(rng, w, h, o.workspace);
  const SheetPlacement placement =
      table_placement(w, h, pose.x_m, pose.y_m, pose.yaw_rad, scene.face_up);
  // Positive curvature turns towards the front normal: towards world +z when the front is up.
  const double up = scene.face_up == markers::Face::kFront ? 1.0 : -1.0;

  scene.across_angle_rad = rng.uniform(0.0, 2 * std::numbers::pi);
  const Eigen::Vector2d a(std::cos(scene.across_angle_rad), std::sin(scene.across_angle_rad));
  const Eigen::Vector2d centre(0.5 * w, 0.5 * h);
  // Half the sheet's extent across the generators, through the centre.
  const double half = 0.5 * (w * std::abs(a.x()) + h * std::abs(a.y()));
  const double reach = w + h;
  const auto radius_for = [&](double bent_length_mm) {
    const double r = rng.uniform(o.min_radius_mm, o.max_radius_mm);
    return std::max(r, bent_length_mm / kMaxTurnRad);
  };

  GeneratorBend bend;
  bend.across_angle_rad = scene.across_angle_rad;
  bend.origin_mm = centre;
  std::vector<CurvaturePiece> pieces;
  switch (scene.bend) {
    case RandomBend::kFlat:
      break;
    case RandomBend::kTrough:
    case RandomBend::kArch: {
      scene.radius_mm = radius_for(2 * half);
      const double k = (scene.bend == RandomBend::kTrough ? up : -up) / scene.radius_mm;
      pieces = {{-reach, reach, k}};
      break;
    }
    case RandomBend::kCurl: {
      const double start = rng.uniform(-0.3, 0.5) * half;  // the curl begins here, along a
      scene.radius_mm = radius_for(half - start);
      bend.origin_mm = centre + start * a;
      pieces = {{0.0, reach, up / scene.radius_mm}};
      break;
    }
    case RandomBend::kDoubleCurl: {
      const double flat = rng.uniform(0.1, 0.6) * half;  // half the flat middle
      scene.radius_mm = radius_for(half - flat);
      pieces = {{-reach, -flat, -up / scene.radius_mm}, {flat, reach, up / scene.radius_mm}};
      break;
    }
    case RandomBend::kSBend: {
      scene.radius_mm = radius_for(2 * half);
      pieces = {{-reach, 0.0, -up / scene.radius_mm}, {0.0, reach, up / scene.radius_mm}};
      break;
    }
    case RandomBend::kFold: {
      scene.radius_mm = rng.uniform(10.0, 25.0);
      const double turn = radians(rng.uniform(20.0, 60.0));
      bend.origin_mm = centre + rng.uniform(-0.5, 0.5) * half * a;
      pieces = {{0.0, scene.radius_mm * turn, up / scene.radius_mm}};
      break;
    }
    case RandomBend::kCornerFold: {
      // The fold line cuts a corner: across direction roughly from the centre to the corner.
      const int corner = rng.index(4);
      const Eigen::Vector2d corners[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
      const Eigen::Vector2d c = corners[corner];
      const Eigen::Vector2d out = (c - centre).normalized();
      scene.across_angle_rad = std::atan2(out.y(), out.x()) + radians(rng.uniform(-15.0, 15.0));
      bend.across_angle_rad = scene.across_angle_rad;
      const Eigen::Vector2d ac(std::cos(scene.across_angle_rad), std::sin(scene.across_angle_rad));
      scene.radius_mm = rng.uniform(10.0, 25.0);
      const double turn = radians(rng.uniform(30.0, 70.0));
      bend.origin_mm = c - rng.uniform(40.0, 90.0) * ac;
      pieces = {{0.0, scene.radius_mm * turn, up / scene.radius_mm}};
      break;
    }
  }
  const bool flat = pieces.empty();
  if (!flat) bend.profile = BendProfile(std::move(pieces));
  const int cols = node_count_for_spacing(w, o.node_spacing_mm);
  const int rows = node_count_for_spacing(h, o.node_spacing_mm);
  scene.sheet =
      flat ? flat_mesh(w, h, cols, rows, placement) : bent_mesh(w, h, cols, rows, placement, bend);
  rest_on_table(scene.sheet);
  return scene;
}

}  // namespace papertrack::sim
