#include "papertrack/sim/sheet_raycast.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace papertrack::sim {
namespace {

// Slab test: does origin + s direction, s in [0, max_s], meet the box?
bool segment_meets_box(const Eigen::Vector3d& origin, const Eigen::Vector3d& inv_direction,
                       double max_s, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double s0 = 0.0, s1 = max_s;
  for (int k = 0; k < 3; ++k) {
    double a = (lo[k] - origin[k]) * inv_direction[k];
    double b = (hi[k] - origin[k]) * inv_direction[k];
    if (std::isnan(a) || std::isnan(b)) {
      // Direction parallel to the slab (0 * inf): inside iff the origin is between the planes.
      if (origin[k] < lo[k] || origin[k] > hi[k]) return false;
      continue;
    }
    if (a > b) std::swap(a, b);
    s0 = std::max(s0, a);
    s1 = std::min(s1, b);
    if (s0 > s1) return false;
  }
  return true;
}

// Moeller-Trumbore: parameter s of the crossing and barycentrics (b1, b2) of corners 1 and 2.
bool ray_triangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                  const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                  double& s, double& b1, double& b2) {
  const Eigen::Vector3d e1 = p1 - p0, e2 = p2 - p0;
  const Eigen::Vector3d q = direction.cross(e2);
  const double det = e1.dot(q);
  if (std::abs(det) < 1e-300) return false;
  const double inv = 1.0 / det;
  const Eigen::Vector3d t = origin - p0;
  b1 = t.dot(q) * inv;
  if (b1 < 0.0 || b1 > 1.0) return false;
  const Eigen::Vector3d r = t.cross(e1);
  b2 = direction.dot(r) * inv;
  if (b2 < 0.0 || b1 + b2 > 1.0) return false;
  s = e2.dot(r) * inv;
  return true;
}

}  // namespace

SheetRaycaster::SheetRaycaster(const SheetMesh& mesh)
    : cols_(mesh.cols), rows_(mesh.rows), nodes_(mesh.nodes_m) {
  if (cols_ < 2 || rows_ < 2 || nodes_.size() != static_cast<std::size_t>(cols_) * rows_ ||
      !(mesh.width_mm > 0) || !(mesh.height_mm > 0)) {
    throw std::invalid_argument("SheetRaycaster: malformed mesh");
  }
  cell_w_mm_ = mesh.width_mm / (cols_ - 1);
  cell_h_mm_ = mesh.height_mm / (rows_ - 1);
  const int cells_x = cols_ - 1, cells_y = rows_ - 1;
  // Blocks of b x b cells with b ~ cells^(1/4): about as many blocks as cells per block.
  block_cells_ = std::max(
      2,
      static_cast<int>(std::lround(std::sqrt(std::sqrt(static_cast<double>(cells_x) * cells_y)))));
  block_cols_ = (cells_x + block_cells_ - 1) / block_cells_;
  block_rows_ = (cells_y + block_cells_ - 1) / block_cells_;
  const double inf = std::numeric_limits<double>::infinity();
  cell_boxes_.resize(static_cast<std::size_t>(cells_x) * cells_y);
  block_boxes_.assign(static_cast<std::size_t>(block_cols_) * block_rows_,
                      Box{Eigen::Vector3d::Constant(inf), Eigen::Vector3d::Constant(-inf)});
  for (int j = 0; j < cells_y; ++j) {
    for (int i = 0; i < cells_x; ++i) {
      Box box{Eigen::Vector3d::Constant(inf), Eigen::Vector3d::Constant(-inf)};
      for (int dj = 0; dj < 2; ++dj) {
        for (int di = 0; di < 2; ++di) {
          const Eigen::Vector3d& p = nodes_[static_cast<std::size_t>(j + dj) * cols_ + i + di];
          box.lo = box.lo.cwiseMin(p);
          box.hi = box.hi.cwiseMax(p);
        }
      }
      // A flat cell has a box of zero thickness; pad so that the slab test cannot miss it.
      box.lo.array() -= 1e-9;
      box.hi.array() += 1e-9;
      cell_boxes_[static_cast<std::size_t>(j) * cells_x + i] = box;
      Box& block =
          block_boxes_[static_cast<std::size_t>(j / block_cells_) * block_cols_ + i / block_cells_];
      block.lo = block.lo.cwiseMin(box.lo);
      block.hi = block.hi.cwiseMax(box.hi);
    }
  }
}

template <typename Accept>
bool SheetRaycaster::visit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                           double max_s, Accept&& accept) const {
  const Eigen::Vector3d inv = direction.cwiseInverse();
  const int cells_x = cols_ - 1, cells_y = rows_ - 1;
  for (int bj = 0; bj < block_rows_; ++bj) {
    for (int bi = 0; bi < block_cols_; ++bi) {
      const Box& block = block_boxes_[static_cast<std::size_t>(bj) * block_cols_ + bi];
      if (!segment_meets_box(origin, inv, max_s, block.lo, block.hi)) continue;
      const int j_end = std::min(cells_y, (bj + 1) * block_cells_);
      const int i_end = std::min(cells_x, (bi + 1) * block_cells_);
      for (int j = bj * block_cells_; j < j_end; ++j) {
        for (int i = bi * block_cells_; i < i_end; ++i) {
          const Box& box = cell_boxes_[static_cast<std::size_t>(j) * cells_x + i];
          if (!segment_meets_box(origin, inv, max_s, box.lo, box.hi)) continue;
          const std::size_t n00 = static_cast<std::size_t>(j) * cols_ + i;
          const Eigen::Vector3d& p00 = nodes_[n00];
          const Eigen::Vector3d& p10 = nodes_[n00 + 1];
          const Eigen::Vector3d& p01 = nodes_[n00 + cols_];
          const Eigen::Vector3d& p11 = nodes_[n00 + cols_ + 1];
          double s = 0, b1 = 0, b2 = 0;
          if (ray_triangle(origin, direction, p00, p10, p11, s, b1, b2) && s > 0 && s < max_s) {
            if (accept(Hit{s, (i + b1 + b2) * cell_w_mm_, (j + b2) * cell_h_mm_})) return true;
          }
          if (ray_triangle(origin, direction, p00, p11, p01, s, b1, b2) && s > 0 && s < max_s) {
            if (accept(Hit{s, (i + b1) * cell_w_mm_, (j + b1 + b2) * cell_h_mm_})) return true;
          }
        }
      }
    }
  }
  return false;
}

std::optional<SheetRaycaster::Hit> SheetRaycaster::first_hit(const Eigen::Vector3d& origin,
                                                             const Eigen::Vector3d& direction,
                                                             double max_distance_m) const {
  std::optional<Hit> nearest;
  visit(origin, direction, max_distance_m, [&](const Hit& hit) {
    if (!nearest || hit.distance_m < nearest->distance_m) nearest = hit;
    return false;
  });
  return nearest;
}

bool SheetRaycaster::segment_blocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                     double x_mm, double y_mm, double exclude_radius_mm) const {
  const double r2 = exclude_radius_mm * exclude_radius_mm;
  // Parametrise the segment by s in (0, 1).
  return visit(from, to - from, 1.0, [&](const Hit& hit) {
    const double dx = hit.x_mm - x_mm, dy = hit.y_mm - y_mm;
    return dx * dx + dy * dy > r2;
  });
}

}  // namespace papertrack::sim
