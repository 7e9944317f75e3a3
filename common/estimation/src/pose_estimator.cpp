#include "papertrack/estimation/pose_estimator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "internal.hpp"
#include "papertrack/estimation/absolute_orientation.hpp"

namespace papertrack::estimation {
namespace {

using detail::CameraModel;
using detail::RayView;
using detail::ViewTerms;

// One camera's view of the marker being estimated: its dots are contiguous in the scratch
// arrays, and `at` finds a dot by its key.
struct ViewSlot {
  std::size_t camera = 0;
  int first = 0;
  int count = 0;
  std::array<std::int16_t, kMaxDotKeys> at{};
  double squared_error = 0;
  bool active = true;
};

}  // namespace

std::string_view to_string(PoseSource source) {
  return source == PoseSource::kMultiView ? "multi-view" : "single-view";
}

struct PoseEstimator::Impl {
  std::vector<geometry::PinholeCamera> cameras;
  std::vector<CameraModel> models;
  EstimatorOptions options;
  EstimateStats stats;
  std::vector<MarkerPose> poses;  // poses[0, pose_count) are this call's
  std::size_t pose_count = 0;

  // Scratch, reused from call to call.
  std::vector<std::size_t> order;
  std::vector<ViewSlot> views;
  std::vector<Eigen::Vector3d> model_m;
  std::vector<Eigen::Vector2d> pixel_px, normalised;
  std::vector<ViewTerms> terms;
  std::vector<RayView> rays;
  std::vector<Eigen::Vector3d> fit_from, fit_to;
  // Per dot key of the current marker.
  std::array<Eigen::Vector2d, kMaxDotKeys> key_paper_mm;
  std::array<Eigen::Vector3d, kMaxDotKeys> key_model_m;
  std::array<Eigen::Vector3d, kMaxDotKeys> key_world_m;
  std::array<bool, kMaxDotKeys> key_seen{}, key_triangulated{};

  void estimate_marker(std::span<const MarkerObservation> all, std::size_t begin, std::size_t end);
  bool gather_views(std::span<const MarkerObservation> all, std::size_t begin, std::size_t end);
  std::optional<geometry::Pose3> single_view_pose(const ViewSlot& view, PoseStatus* status);
  int triangulate_active();
  /// The pose from the active views (triangulation and absolute orientation, or one view's pose
  /// as the start), refined over all of them and scored per view.
  std::optional<geometry::Pose3> fit_active();
  /// Largest RMS reprojection error of an active view (as scored last), and which view.
  double worst_active_rms(ViewSlot** worst);
  geometry::Pose3 refine_active(const geometry::Pose3& initial, const RefineOptions& options);
  void score_active(const geometry::Pose3& pose);
  void emit(int marker_id, const geometry::Pose3& pose, PoseSource source, int dropped);
};

bool PoseEstimator::Impl::gather_views(std::span<const MarkerObservation> all, std::size_t begin,
                                       std::size_t end) {
  views.clear();
  model_m.clear();
  pixel_px.clear();
  normalised.clear();
  key_seen.fill(false);
  for (std::size_t k = begin; k < end; ++k) {
    const MarkerObservation& obs = all[order[k]];
    if (!views.empty() && views.back().camera == obs.camera_index) {
      ++stats.duplicate_views;
      continue;
    }
    const geometry::PinholeCamera& camera = cameras[obs.camera_index];
    ViewSlot view;
    view.camera = obs.camera_index;
    view.first = static_cast<int>(model_m.size());
    view.at.fill(-1);
    for (const DotObservation& dot : obs.dots) {
      if (!is_valid_dot_identity(dot.bar, dot.index)) continue;
      if (!dot.pixel_px.allFinite() || !dot.paper_mm.allFinite()) continue;
      const int key = dot_key(dot.bar, dot.index);
      if (view.at[key] >= 0) continue;  // the same dot twice: keep the first
      view.at[key] = static_cast<std::int16_t>(view.count++);
      const Eigen::Vector3d model = marker_point_m(dot.paper_mm, obs.center_paper_mm);
      model_m.push_back(model);
      pixel_px.push_back(dot.pixel_px);
      Eigen::Vector2d n;
      if (!models[obs.camera_index].undistort(dot.pixel_px, n)) n = camera.undistort(dot.pixel_px);
      normalised.push_back(n);
      if (!key_seen[key]) {
        key_seen[key] = true;
        key_paper_mm[key] = dot.paper_mm;
        key_model_m[key] = model;
      }
    }
    if (view.count == 0) {
      ++stats.bad_observations;
      continue;
    }
    views.push_back(view);
  }
  return !views.empty();
}

std::optional<geometry::Pose3> PoseEstimator::Impl::single_view_pose(const ViewSlot& view,
                                                                     PoseStatus* status) {
  std::array<Eigen::Vector2d, kMaxDotKeys> paper;
  for (int i = 0; i < view.count; ++i)
    paper[i] = model_m[view.first + i].head<2>() * 1e3;
  const ViewPose pose = detail::single_view_pose(
      std::span<const Eigen::Vector3d>(model_m.data() + view.first, view.count),
      std::span<const Eigen::Vector2d>(paper.data(), view.count),
      std::span<const Eigen::Vector2d>(normalised.data() + view.first, view.count),
      std::span<const Eigen::Vector2d>(pixel_px.data() + view.first, view.count),
      models[view.camera], options.single_view);
  *status = pose.status;
  if (!pose.ok()) return std::nullopt;
  return pose.world_T_marker;
}

int PoseEstimator::Impl::triangulate_active() {
  key_triangulated.fill(false);
  int count = 0;
  for (int key = 0; key < kMaxDotKeys; ++key) {
    if (!key_seen[key]) continue;
    rays.clear();
    for (const ViewSlot& view : views) {
      if (!view.active || view.at[key] < 0) continue;
      const std::size_t i = static_cast<std::size_t>(view.first + view.at[key]);
      rays.push_back({&models[view.camera], normalised[i], pixel_px[i]});
    }
    if (rays.size() < 2) continue;
    const std::optional<Eigen::Vector3d> point =
        detail::triangulate_rays(rays, options.triangulation);
    if (!point) continue;
    key_world_m[key] = *point;
    key_triangulated[key] = true;
    ++count;
  }
  return count;
}

geometry::Pose3 PoseEstimator::Impl::refine_active(const geometry::Pose3& initial,
                                                   const RefineOptions& refine) {
  terms.clear();
  for (const ViewSlot& view : views) {
    if (!view.active) continue;
    terms.push_back({&models[view.camera],
                     std::span<const Eigen::Vector3d>(model_m.data() + view.first, view.count),
                     std::span<const Eigen::Vector2d>(pixel_px.data() + view.first, view.count)});
  }
  return detail::refine_pose(terms, initial, refine);
}

void PoseEstimator::Impl::score_active(const geometry::Pose3& pose) {
  for (ViewSlot& view : views) {
    if (!view.active) continue;
    const ViewTerms term{
        &models[view.camera],
        std::span<const Eigen::Vector3d>(model_m.data() + view.first, view.count),
        std::span<const Eigen::Vector2d>(pixel_px.data() + view.first, view.count)};
    view.squared_error = detail::view_squared_error(term, pose);
  }
}

void PoseEstimator::Impl::emit(int marker_id, const geometry::Pose3& pose, PoseSource source,
                               int dropped) {
  if (pose_count == poses.size()) poses.emplace_back();
  MarkerPose& out = poses[pose_count++];
  out.marker_id = marker_id;
  out.world_T_marker = pose;
  out.source = source;
  out.views_dropped = dropped;
  out.views_used = 0;
  out.cameras_used.clear();
  out.dots.clear();
  double squared = 0;
  int terms_used = 0;
  std::array<int, kMaxDotKeys> views_of_key{};
  for (const ViewSlot& view : views) {
    if (!view.active) continue;
    ++out.views_used;
    out.cameras_used.push_back(view.camera);
    squared += view.squared_error;
    terms_used += view.count;
    for (int key = 0; key < kMaxDotKeys; ++key)
      views_of_key[key] += view.at[key] >= 0;
  }
  out.residual_rms_px = terms_used > 0 ? std::sqrt(squared / terms_used) : 0.0;
  for (int key = 0; key < kMaxDotKeys; ++key) {
    if (views_of_key[key] == 0) continue;
    EstimatedDot dot;
    dot.bar = key / markers::kMaxDotsPerBar;
    dot.index = key % markers::kMaxDotsPerBar;
    dot.paper_mm = key_paper_mm[key];
    dot.views = views_of_key[key];
    dot.world_m =
        dot.views >= 2 && key_triangulated[key] ? key_world_m[key] : pose * key_model_m[key];
    out.dots.push_back(dot);
  }
  if (source == PoseSource::kMultiView) {
    ++stats.multi_view;
  } else {
    ++stats.single_view;
  }
  stats.views_dropped += dropped;
}

void PoseEstimator::Impl::estimate_marker(std::span<const MarkerObservation> all, std::size_t begin,
                                          std::size_t end) {
  ++stats.markers;
  const int marker_id = all[order[begin]].marker_id;
  if (!gather_views(all, begin, end)) {
    ++stats.refused;
    return;
  }
  // The marker's dots over all views: enough of them, and not on one line.
  std::array<Eigen::Vector2d, kMaxDotKeys> paper;
  int distinct = 0;
  for (int key = 0; key < kMaxDotKeys; ++key) {
    if (key_seen[key]) paper[distinct++] = key_paper_mm[key];
  }
  if (distinct < 3 || line_fit_rms(std::span<const Eigen::Vector2d>(paper.data(), distinct)) <
                          options.single_view.min_dot_spread_mm) {
    ++stats.refused;
    return;
  }

  int dropped = 0;
  for (;;) {
    int active = 0;
    for (const ViewSlot& v : views)
      active += v.active;
    if (active == 1) {
      ViewSlot* view = nullptr;
      for (ViewSlot& v : views) {
        if (v.active) view = &v;
      }
      PoseStatus status = PoseStatus::kOk;
      const std::optional<geometry::Pose3> pose = single_view_pose(*view, &status);
      if (!pose) {
        ++stats.refused;
        return;
      }
      key_triangulated.fill(false);
      score_active(*pose);
      emit(marker_id, *pose, PoseSource::kSingleView, dropped);
      return;
    }

    const std::optional<geometry::Pose3> pose = fit_active();
    if (!pose) {
      ++stats.refused;
      return;
    }
    ViewSlot* worst = nullptr;
    if (worst_active_rms(&worst) <= options.max_view_rms_px) {
      emit(marker_id, *pose, PoseSource::kMultiView, dropped);
      return;
    }
    // A view disagrees. The worst-fitting view of a fit that includes an outlier is not always
    // the outlier (the fit leans towards it), so with three or more views the one to drop is the
    // view without which the others agree best. With two views nothing tells them apart: the
    // worse-fitting goes (the fit leans towards the view with more dots).
    if (active >= 3) {
      ViewSlot* best = nullptr;
      double best_rms = std::numeric_limits<double>::infinity();
      for (ViewSlot& v : views) {
        if (!v.active) continue;
        v.active = false;
        if (fit_active()) {
          const double rms = worst_active_rms(nullptr);
          if (rms < best_rms) {
            best_rms = rms;
            best = &v;
          }
        }
        v.active = true;
      }
      if (best != nullptr) worst = best;
    }
    worst->active = false;
    ++dropped;
  }
}

std::optional<geometry::Pose3> PoseEstimator::Impl::fit_active() {
  // Absolute orientation of the model onto the triangulated dots...
  std::optional<geometry::Pose3> pose;
  if (triangulate_active() >= 3) {
    fit_from.clear();
    fit_to.clear();
    for (int key = 0; key < kMaxDotKeys; ++key) {
      if (!key_triangulated[key]) continue;
      fit_from.push_back(key_model_m[key]);
      fit_to.push_back(key_world_m[key]);
    }
    pose = fit_rigid_transform(fit_from, fit_to);
  }
  // ...or, with too few of them, the best single view's pose as the start, which is further
  // off (single views are weak in depth and tilt) and gets the single view's iterations.
  RefineOptions refine = options.multi_view_refine;
  if (!pose) {
    refine.max_iterations =
        std::max(refine.max_iterations, options.single_view.refine.max_iterations);
    const ViewSlot* tried[2] = {nullptr, nullptr};
    for (int attempt = 0; attempt < 2 && !pose; ++attempt) {  // the two views with most dots
      const ViewSlot* most = nullptr;
      for (const ViewSlot& v : views) {
        if (!v.active || &v == tried[0]) continue;
        if (most == nullptr || v.count > most->count) most = &v;
      }
      if (most == nullptr) break;
      tried[attempt] = most;
      PoseStatus status = PoseStatus::kOk;
      pose = single_view_pose(*most, &status);
    }
    if (!pose) return std::nullopt;
  }
  pose = refine_active(*pose, refine);
  score_active(*pose);
  return pose;
}

double PoseEstimator::Impl::worst_active_rms(ViewSlot** worst) {
  double worst_rms = 0;
  for (ViewSlot& v : views) {
    if (!v.active) continue;
    const double rms = std::sqrt(v.squared_error / v.count);
    if (!(rms <= worst_rms)) {  // NaN or infinity (a point behind) counts as worst
      worst_rms = rms;
      if (worst != nullptr) *worst = &v;
    }
  }
  return worst_rms;
}

PoseEstimator::PoseEstimator(std::vector<geometry::PinholeCamera> cameras, EstimatorOptions options)
    : impl_(std::make_unique<Impl>()) {
  if (cameras.empty()) throw std::invalid_argument("PoseEstimator: no cameras");
  if (options.single_view.min_dots < 4) {
    throw std::invalid_argument("PoseEstimator: single_view.min_dots must be >= 4");
  }
  if (!std::isfinite(options.max_view_rms_px) || options.max_view_rms_px <= 0) {
    throw std::invalid_argument("PoseEstimator: max_view_rms_px must be finite and > 0");
  }
  if (options.single_view.refine.max_iterations < 0 ||
      options.multi_view_refine.max_iterations < 0 || options.triangulation.refine_iterations < 0) {
    throw std::invalid_argument("PoseEstimator: iteration counts must be >= 0");
  }
  if (!std::isfinite(options.single_view.refine.huber_px) ||
      !std::isfinite(options.multi_view_refine.huber_px) ||
      !std::isfinite(options.single_view.min_dot_spread_mm) ||
      !(options.single_view.max_residual_rms_px > 0) ||
      !std::isfinite(options.triangulation.min_ray_angle_rad)) {
    throw std::invalid_argument("PoseEstimator: options must be finite");
  }
  impl_->cameras = std::move(cameras);
  impl_->options = options;
  for (const geometry::PinholeCamera& c : impl_->cameras) {
    impl_->models.push_back(CameraModel::of(c));
  }
}

PoseEstimator::~PoseEstimator() = default;
PoseEstimator::PoseEstimator(PoseEstimator&&) noexcept = default;
PoseEstimator& PoseEstimator::operator=(PoseEstimator&&) noexcept = default;

std::span<const MarkerPose> PoseEstimator::estimate(
    std::span<const MarkerObservation> observations) {
  Impl& m = *impl_;
  m.stats = EstimateStats{};
  m.stats.observations = static_cast<int>(observations.size());
  m.pose_count = 0;
  m.order.clear();
  for (std::size_t i = 0; i < observations.size(); ++i) {
    if (observations[i].camera_index >= m.cameras.size()) {
      ++m.stats.bad_observations;
      continue;
    }
    m.order.push_back(i);
  }
  std::stable_sort(m.order.begin(), m.order.end(), [&](std::size_t a, std::size_t b) {
    const MarkerObservation &x = observations[a], &y = observations[b];
    if (x.marker_id != y.marker_id) return x.marker_id < y.marker_id;
    return x.camera_index < y.camera_index;
  });
  for (std::size_t begin = 0; begin < m.order.size();) {
    std::size_t end = begin + 1;
    while (end < m.order.size() &&
           observations[m.order[end]].marker_id == observations[m.order[begin]].marker_id) {
      ++end;
    }
    m.estimate_marker(observations, begin, end);
    begin = end;
  }
  return {m.poses.data(), m.pose_count};
}

const EstimateStats& PoseEstimator::last_stats() const {
  return impl_->stats;
}
const std::vector<geometry::PinholeCamera>& PoseEstimator::cameras() const {
  return impl_->cameras;
}
const EstimatorOptions& PoseEstimator::options() const {
  return impl_->options;
}

}  // namespace papertrack::estimation
