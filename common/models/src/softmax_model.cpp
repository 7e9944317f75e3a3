#include "papertrack/models/softmax_model.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "papertrack/models/surface_grid.hpp"
#include "papertrack/models/surface_pose.hpp"

namespace papertrack::models {

SoftMaxModel::SoftMaxModel(const markers::SheetLayout& layout, const SoftMaxOptions& options)
    : layout_(layout), options_(options) {
  if (!std::isfinite(options.sigma_mm) || options.sigma_mm <= 0) {
    throw std::invalid_argument("softmax: sigma_mm must be a positive number");
  }
  const Eigen::Vector2i size = grid_size_for(layout, options.quads_per_marker);
  state_.kind = ModelKind::kSoftMax;
  state_.surface = make_paper_grid(layout.spec(), size.x(), size.y());
  centres_mm_ = marker_centres_mm(layout);
  const std::size_t nodes = state_.surface.paper_mm.size(), markers = centres_mm_.size();
  exponent_.resize(nodes * markers);
  weight_.resize(nodes * markers);
  const double inv_two_sigma_sq = 1.0 / (2.0 * options.sigma_mm * options.sigma_mm);
  for (std::size_t n = 0; n < nodes; ++n) {
    for (std::size_t m = 0; m < markers; ++m) {
      const double e =
          (state_.surface.paper_mm[n] - centres_mm_[m]).squaredNorm() * inv_two_sigma_sq;
      exponent_[n * markers + m] = e;
      weight_[n * markers + m] = std::exp(-e);
    }
  }
  patches_.resize(markers);
  seen_.reserve(markers);
  reset();
}

void SoftMaxModel::reset() {
  const Eigen::Vector2i size = grid_size_for(layout_, options_.quads_per_marker);
  PaperState fresh;
  fresh.kind = ModelKind::kSoftMax;
  fresh.surface = make_paper_grid(layout_.spec(), size.x(), size.y());
  fresh.markers = initial_marker_states(layout_);
  fresh.world_T_sheet = sheet_frame(fresh.surface, layout_.spec());
  fresh.face_up = face_up(fresh.world_T_sheet);
  state_ = std::move(fresh);
  ever_seen_.assign(centres_mm_.size(), false);
}

SoftMaxModel::Patch SoftMaxModel::fit_patch(const estimation::MarkerPose& pose,
                                            const Eigen::Vector2d& centre_mm) {
  // Least squares w = A (q, 1) with q = p - c: normal equations of a 3 x 3 system.
  Eigen::Matrix3d qtq = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d qtw = Eigen::Matrix3d::Zero();
  for (const auto& dot : pose.dots) {
    const Eigen::Vector3d q(dot.paper_mm.x() - centre_mm.x(), dot.paper_mm.y() - centre_mm.y(),
                            1.0);
    qtq += q * q.transpose();
    qtw += q * dot.world_m.transpose();
  }
  Patch patch;
  if (pose.dots.size() >= 3) {
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(qtq);
    // Collinear dots leave the plane's tilt about their line free: use the pose instead.
    if (ldlt.info() == Eigen::Success && ldlt.rcond() > 1e-9) {
      const Eigen::Matrix3d at = ldlt.solve(qtw);  // A^T
      if (at.allFinite()) {
        patch.linear = at.topRows<2>().transpose();
        patch.offset = at.row(2).transpose();
        return patch;
      }
    }
  }
  // The marker's plane from its pose: dot at paper p is at R ((p - c) / 1000, 0) + t.
  patch.linear = pose.world_T_marker.linear().leftCols<2>() * 1e-3;
  patch.offset = pose.world_T_marker.translation();
  return patch;
}

const PaperState& SoftMaxModel::update(const ModelInput& raw) {
  const ModelInput input =
      with_single_view_depths(raw, layout_, fused_poses_, options_.single_view_depth);
  const auto start = std::chrono::steady_clock::now();
  const auto finish = [&]() -> const PaperState& {
    state_.update_duration_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return state_;
  };

  const std::size_t markers = centres_mm_.size();
  seen_.clear();
  for (const auto& pose : input.poses) {
    if (!is_usable_pose(pose, layout_)) continue;
    const auto it = std::lower_bound(state_.markers.begin(), state_.markers.end(), pose.marker_id,
                                     [](const MarkerState& s, int id) { return s.id < id; });
    const int m = static_cast<int>(it - state_.markers.begin());
    if (std::find(seen_.begin(), seen_.end(), m) != seen_.end()) continue;  // a duplicate id
    patches_[m] = fit_patch(pose, centres_mm_[m]);
    seen_.push_back(m);
  }
  if (seen_.empty() || !std::isfinite(input.time_s)) {
    state_.stale = true;
    return finish();
  }

  SurfaceGrid& grid = state_.surface;
  const std::size_t nodes = grid.paper_mm.size();
  for (std::size_t n = 0; n < nodes; ++n) {
    const double* w = &weight_[n * markers];
    double sum = 0;
    Eigen::Vector3d acc = Eigen::Vector3d::Zero();
    const Eigen::Vector2d& p = grid.paper_mm[n];
    for (const int m : seen_) {
      const Patch& patch = patches_[m];
      acc += w[m] * (patch.linear * (p - centres_mm_[m]) + patch.offset);
      sum += w[m];
    }
    if (!(sum > std::numeric_limits<double>::min())) {
      // Every kernel underflowed (a node far from all seen markers for a small sigma): the same
      // blend with the weights scaled by the nearest marker's.
      const double* e = &exponent_[n * markers];
      double e_min = std::numeric_limits<double>::infinity();
      for (const int m : seen_)
        e_min = std::min(e_min, e[m]);
      acc.setZero();
      sum = 0;
      for (const int m : seen_) {
        const double wm = std::exp(e_min - e[m]);
        acc += wm * (patches_[m].linear * (p - centres_mm_[m]) + patches_[m].offset);
        sum += wm;
      }
    }
    grid.nodes_m[n] = acc / sum;
  }
  update_normals(grid);

  // Markers: the seen ones from their own patch, the hidden ones as last seen (or, never seen,
  // where the blended surface puts them).
  for (auto& s : state_.markers)
    s.seen = false;
  for (const int m : seen_) {
    const Patch& patch = patches_[m];
    MarkerState& s = state_.markers[m];
    const Eigen::Vector3d ex = patch.linear.col(0).normalized();
    const Eigen::Vector3d ez = ex.cross(patch.linear.col(1)).normalized();
    s.seen = true;
    s.world_T_marker = Pose3::Identity();
    s.world_T_marker.linear().col(0) = ex;
    s.world_T_marker.linear().col(1) = ez.cross(ex);
    s.world_T_marker.linear().col(2) = ez;
    s.world_T_marker.translation() = patch.offset;
    ever_seen_[m] = true;
  }
  for (std::size_t m = 0; m < markers; ++m) {
    if (!ever_seen_[m]) state_.markers[m].world_T_marker = surface_pose(grid, centres_mm_[m]);
  }

  state_.world_T_sheet = sheet_frame(grid, layout_.spec());
  state_.face_up = face_up(state_.world_T_sheet);
  state_.residual_rms_m = centre_residual_rms_m(grid, input.poses, layout_);
  state_.data_time_s = input.time_s;
  state_.initialised = true;
  state_.stale = false;
  ++state_.updates;
  return finish();
}

}  // namespace papertrack::models
