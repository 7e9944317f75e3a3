#include "papertrack/sim/sheet_shapes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace papertrack::sim {
namespace {

// sin(x) / x, accurate near 0.
double sinc(double x) {
  if (std::abs(x) < 1e-4) return 1.0 - x * x / 6.0;
  return std::sin(x) / x;
}

// Walks a unit-speed curve of constant curvature from (point, heading) by ds (either sign):
// the chord of an arc is ds sinc(kappa ds / 2) long and points along the mean heading.
void advance(double kappa, double ds, double& heading, Eigen::Vector2d& point) {
  const double turn = kappa * ds;
  const double mean = heading + 0.5 * turn;
  const double chord = ds * sinc(0.5 * turn);
  point += chord * Eigen::Vector2d(std::cos(mean), std::sin(mean));
  heading += turn;
}

}  // namespace

int node_count_for_spacing(double length_mm, double max_spacing_mm) {
  if (!(length_mm > 0) || !(max_spacing_mm > 0) || !std::isfinite(length_mm / max_spacing_mm)) {
    throw std::invalid_argument("node_count_for_spacing: length and spacing must be > 0");
  }
  return std::max(2, static_cast<int>(std::ceil(length_mm / max_spacing_mm - 1e-9)) + 1);
}

SheetPlacement table_placement(double width_mm, double height_mm, double x_m, double y_m,
                               double yaw_rad, markers::Face face_up, double z_m) {
  SheetPlacement p;
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  p.x_axis = Eigen::Vector3d(c, s, 0.0);
  // Front up: paper y is paper x turned by -90 degrees (x cross y = -z, paper z into the table).
  p.y_axis =
      face_up == markers::Face::kFront ? Eigen::Vector3d(s, -c, 0.0) : Eigen::Vector3d(-s, c, 0.0);
  const Eigen::Vector3d centre(x_m, y_m, z_m);
  p.origin_m = centre - 1e-3 * (0.5 * width_mm * p.x_axis + 0.5 * height_mm * p.y_axis);
  return p;
}

BendProfile::BendProfile(std::vector<CurvaturePiece> pieces) : pieces_(std::move(pieces)) {
  std::sort(pieces_.begin(), pieces_.end(),
            [](const CurvaturePiece& a, const CurvaturePiece& b) { return a.s0_mm < b.s0_mm; });
  for (std::size_t k = 0; k < pieces_.size(); ++k) {
    const CurvaturePiece& p = pieces_[k];
    if (!std::isfinite(p.s0_mm) || !std::isfinite(p.s1_mm) || !std::isfinite(p.curvature_per_mm) ||
        !(p.s1_mm > p.s0_mm)) {
      throw std::invalid_argument("BendProfile: a piece needs finite s0 < s1 and curvature");
    }
    if (k > 0 && p.s0_mm < pieces_[k - 1].s1_mm) {
      throw std::invalid_argument("BendProfile: pieces overlap");
    }
  }
  std::vector<double> s = {0.0};
  for (const CurvaturePiece& p : pieces_) {
    s.push_back(p.s0_mm);
    s.push_back(p.s1_mm);
  }
  std::sort(s.begin(), s.end());
  s.erase(std::unique(s.begin(), s.end()), s.end());
  knots_.resize(s.size());
  for (std::size_t k = 0; k < s.size(); ++k)
    knots_[k].s_mm = s[k];
  curvature_after_.assign(s.size(), 0.0);
  for (std::size_t k = 0; k + 1 < s.size(); ++k) {
    const double mid = 0.5 * (s[k] + s[k + 1]);
    for (const CurvaturePiece& p : pieces_) {
      if (mid > p.s0_mm && mid < p.s1_mm) curvature_after_[k] = p.curvature_per_mm;
    }
  }
  // Integrate outwards from s = 0 (heading 0, point 0) in both directions.
  const std::size_t zero = static_cast<std::size_t>(std::find(s.begin(), s.end(), 0.0) - s.begin());
  for (std::size_t k = zero; k + 1 < s.size(); ++k) {
    knots_[k + 1].heading_rad = knots_[k].heading_rad;
    knots_[k + 1].point_mm = knots_[k].point_mm;
    advance(curvature_after_[k], s[k + 1] - s[k], knots_[k + 1].heading_rad,
            knots_[k + 1].point_mm);
  }
  for (std::size_t k = zero; k > 0; --k) {
    knots_[k - 1].heading_rad = knots_[k].heading_rad;
    knots_[k - 1].point_mm = knots_[k].point_mm;
    advance(curvature_after_[k - 1], s[k - 1] - s[k], knots_[k - 1].heading_rad,
            knots_[k - 1].point_mm);
  }
}

Eigen::Vector2d BendProfile::point_mm(double s_mm) const {
  if (knots_.empty()) return Eigen::Vector2d(s_mm, 0.0);
  std::size_t k = 0;
  while (k + 1 < knots_.size() && knots_[k + 1].s_mm <= s_mm)
    ++k;
  const bool before = s_mm < knots_.front().s_mm;
  const Knot& knot = knots_[k];
  double heading = knot.heading_rad;
  Eigen::Vector2d point = knot.point_mm;
  advance(before ? 0.0 : curvature_after_[k], s_mm - knot.s_mm, heading, point);
  return point;
}

double BendProfile::heading_rad(double s_mm) const {
  if (knots_.empty()) return 0.0;
  std::size_t k = 0;
  while (k + 1 < knots_.size() && knots_[k + 1].s_mm <= s_mm)
    ++k;
  if (s_mm < knots_.front().s_mm) return knots_.front().heading_rad;
  return knots_[k].heading_rad + curvature_after_[k] * (s_mm - knots_[k].s_mm);
}

Eigen::Vector3d GeneratorBend::point_m(const SheetPlacement& placement, double x_mm,
                                       double y_mm) const {
  const Eigen::Vector2d a(std::cos(across_angle_rad), std::sin(across_angle_rad));
  const Eigen::Vector2d g(-a.y(), a.x());
  const Eigen::Vector2d d = Eigen::Vector2d(x_mm, y_mm) - origin_mm;
  const double s = d.dot(a);
  const double along = d.dot(g);
  const Eigen::Vector2d c = profile.point_mm(s);
  return placement.point_m(origin_mm.x(), origin_mm.y()) +
         1e-3 * (along * placement.direction(g.x(), g.y()) +
                 c.x() * placement.direction(a.x(), a.y()) + c.y() * placement.front_normal());
}

namespace {
template <typename PointOf>
SheetMesh grid_mesh(double width_mm, double height_mm, int cols, int rows, PointOf point_of) {
  if (cols < 2 || rows < 2 || !(width_mm > 0) || !(height_mm > 0)) {
    throw std::invalid_argument("sheet mesh: needs cols, rows >= 2 and a positive paper size");
  }
  SheetMesh mesh;
  mesh.width_mm = width_mm;
  mesh.height_mm = height_mm;
  mesh.cols = cols;
  mesh.rows = rows;
  mesh.nodes_m.reserve(static_cast<std::size_t>(cols) * rows);
  for (int j = 0; j < rows; ++j) {
    const double y_mm = height_mm * j / (rows - 1);
    for (int i = 0; i < cols; ++i) {
      mesh.nodes_m.push_back(point_of(width_mm * i / (cols - 1), y_mm));
    }
  }
  return mesh;
}
}  // namespace

SheetMesh flat_mesh(double width_mm, double height_mm, int cols, int rows,
                    const SheetPlacement& placement) {
  return grid_mesh(width_mm, height_mm, cols, rows,
                   [&](double x, double y) { return placement.point_m(x, y); });
}

SheetMesh bent_mesh(double width_mm, double height_mm, int cols, int rows,
                    const SheetPlacement& placement, const GeneratorBend& bend) {
  return grid_mesh(width_mm, height_mm, cols, rows,
                   [&](double x, double y) { return bend.point_m(placement, x, y); });
}

double lowest_z_m(const SheetMesh& mesh) {
  double z = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : mesh.nodes_m)
    z = std::min(z, p.z());
  return z;
}

void rest_on_table(SheetMesh& mesh, double z_m) {
  const double dz = z_m - lowest_z_m(mesh);
  for (Eigen::Vector3d& p : mesh.nodes_m)
    p.z() += dz;
}

double max_edge_strain(const SheetMesh& mesh) {
  const double dx = 1e-3 * mesh.width_mm / (mesh.cols - 1);
  const double dy = 1e-3 * mesh.height_mm / (mesh.rows - 1);
  double worst = 0.0;
  for (int j = 0; j < mesh.rows; ++j) {
    for (int i = 0; i < mesh.cols; ++i) {
      if (i + 1 < mesh.cols) {
        worst = std::max(worst, std::abs((mesh.node(i + 1, j) - mesh.node(i, j)).norm() / dx - 1));
      }
      if (j + 1 < mesh.rows) {
        worst = std::max(worst, std::abs((mesh.node(i, j + 1) - mesh.node(i, j)).norm() / dy - 1));
      }
    }
  }
  return worst;
}

}  // namespace papertrack::sim
