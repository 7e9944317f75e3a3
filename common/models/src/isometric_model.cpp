#include "papertrack/models/isometric_model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "isometric_problem.hpp"
#include "papertrack/models/surface_grid.hpp"

namespace papertrack::models {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Areas of paper the bending and prior weights are given per (IsometricOptions).
constexpr double kReferenceAreaMm2 = 100.0;

bool finite_pose(const Pose3& pose) {
  return pose.matrix().allFinite();
}

void check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("IsometricOptions: ") + what);
}

void validate(const IsometricOptions& o) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  check(o.solve_quads_per_marker >= 1, "solve_quads_per_marker must be >= 1");
  check(positive(o.huber_px), "huber_px must be > 0");
  check(positive(o.stretch_sigma_m), "stretch_sigma_m must be > 0");
  check(positive(o.shear_sigma_m), "shear_sigma_m must be > 0");
  check(positive(o.curvature_sigma_per_m), "curvature_sigma_per_m must be > 0");
  check(positive(o.prior_sigma_m), "prior_sigma_m must be > 0");
  check(std::isfinite(o.curvature_change_sigma_per_m2) && o.curvature_change_sigma_per_m2 >= 0,
        "curvature_change_sigma_per_m2 must be >= 0");
  check(positive(o.initial_prior_sigma_m), "initial_prior_sigma_m must be > 0");
  check(positive(o.initial_blend_sigma_mm), "initial_blend_sigma_mm must be > 0");
  check(positive(o.point_sigma_m), "point_sigma_m must be > 0");
  check(positive(o.reseed_distance_m), "reseed_distance_m must be > 0");
  check(positive(o.reseed_px), "reseed_px must be > 0");
  check(o.motion_iterations >= 0, "motion_iterations must be >= 0");
  check(std::isfinite(o.table_z_m), "table_z_m must be finite");
  check(positive(o.table_sigma_m), "table_sigma_m must be > 0");
  check(o.shape_memory >= 0 && o.shape_memory <= 1, "shape_memory must be in [0, 1]");
  check(o.warm_iterations >= 1 && o.cold_iterations >= 1, "iterations must be >= 1");
  check(std::isfinite(o.step_tolerance_m) && o.step_tolerance_m >= 0,
        "step_tolerance_m must be >= 0");
  check(o.cold_settle_passes >= 0, "cold_settle_passes must be >= 0");
  check(std::isfinite(o.cold_settle_tolerance_m) && o.cold_settle_tolerance_m >= 0,
        "cold_settle_tolerance_m must be >= 0");
}

// The rigid motion that best maps points a onto b (Kabsch); translation only for fewer than three
// or nearly collinear points. Identity when it fits worse than not moving at all.
Pose3 rigid_alignment(const std::vector<Eigen::Vector3d>& a,
                      const std::vector<Eigen::Vector3d>& b) {
  Pose3 best = Pose3::Identity();
  if (a.empty()) return best;
  const auto rms = [&](const Pose3& t) {
    double sum = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      sum += (t * a[i] - b[i]).squaredNorm();
    return sum;
  };
  Eigen::Vector3d ma = Eigen::Vector3d::Zero(), mb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= static_cast<double>(a.size());
  mb /= static_cast<double>(a.size());
  Pose3 candidate = Pose3::Identity();
  candidate.translation() = mb - ma;
  // Rotation only when the points span a plane well beyond their noise: about the line of nearly
  // collinear points (one row of markers) it is noise, and once was 140 degrees.
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : a)
    spread += (p - ma) * (p - ma).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> axes(spread / static_cast<double>(a.size()));
  constexpr double kMinSpreadM = 10e-3;  // RMS across the points' main direction
  if (a.size() >= 3 && axes.eigenvalues()(1) > kMinSpreadM * kMinSpreadM) {
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < a.size(); ++i)
      cov += (b[i] - mb) * (a[i] - ma).transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
    {
      Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
      if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1.0;
      candidate.linear() = svd.matrixU() * d * svd.matrixV().transpose();
      candidate.translation() = mb - candidate.linear() * ma;
    }
  }
  if (candidate.matrix().allFinite() && rms(candidate) < rms(best)) best = candidate;
  return best;
}

}  // namespace

struct IsometricModel::Impl {
  markers::SheetLayout layout;
  IsometricOptions options;
  detail::IsoProblem problem;
  std::unique_ptr<detail::GaussNewtonSolver> gauss_newton;
  double area_scale = 1.0;  // sqrt(cell area / reference area)
  bool same_grid = false;   // the solve mesh is the output grid

  std::vector<Eigen::Vector3d> nodes;  // solve mesh, the last good solution
  bool have_solution = false;
  SurfaceGrid solve_grid;  // the solve mesh as a SurfaceGrid, for interpolation
  PaperState state;
  IsometricSolveStats stats;

  // Per-update scratch.
  std::vector<const estimation::MarkerPose*> poses;
  std::vector<estimation::MarkerPose> fused_poses;  // the input's, single-view depths fused
  std::vector<int> ray_ids;                         // marker ids of the rays used
  // The observed centres of the last good update, by marker id (NaN: not observed).
  std::vector<Eigen::Vector3d> last_observed;
  std::vector<Eigen::Vector3d> before, model_centres, observed_centres;
  std::vector<Eigen::Vector3d> blend, warm_nodes;
  std::vector<double> fresh;     // per node: 1 starts afresh from the poses, 0 from memory
  std::vector<double> memory;    // per node: shape memory of the bending term
  std::vector<bool> surprising;  // per pose: far from the previous shape
  // Per node: a dot ray has constrained it (through its cell) since the node last started afresh.
  // Nodes never observed keep only a weak memory: their shape is the regularisers' guess. Kept as
  // the set of cameras (bit camera_index % 64) whose rays did: a node only one camera has seen is
  // poorly determined along that camera's rays (a cold start from the first camera to deliver
  // put a curved sheet's rim 20-35 mm off, and full memory then held it there), so its memory is
  // as weak as an unobserved node's until a second camera has seen it.
  std::vector<std::uint64_t> observed;
  std::vector<std::uint64_t> ray_cameras;  // per ray used: its camera's bit
  Pose3 motion_applied = Pose3::Identity();
  std::vector<Eigen::Vector3d> ray_points;  // the previous shape's point of each ray
  std::vector<double> marker_error_px2;
  std::vector<int> marker_rays;
  std::vector<double> d2;

  Impl(const markers::SheetLayout& l, const IsometricOptions& o) : layout(l), options(o) {
    validate(options);
    const markers::SheetSpec& spec = layout.spec();
    const Eigen::Vector2i solve_size = grid_size_for(layout, options.solve_quads_per_marker);
    const Eigen::Vector2i out_size = grid_size_for(layout, 4);
    problem.mesh = {solve_size.x(), solve_size.y(), spec.width_mm, spec.height_mm};
    same_grid = solve_size == out_size;
    area_scale = std::sqrt(problem.mesh.hx_m() * problem.mesh.hy_m() * 1e6 / kReferenceAreaMm2);
    const bool third_order = options.curvature_change_sigma_per_m2 > 0;
    detail::add_regularisers(
        problem, area_scale / options.curvature_sigma_per_m,
        third_order ? area_scale / options.curvature_change_sigma_per_m2 : 0.0);
    problem.huber = options.huber_px;
    problem.stretch_weight = 1.0 / options.stretch_sigma_m;
    problem.shear_weight = 1.0 / options.shear_sigma_m;
    problem.point_weight = 1.0 / options.point_sigma_m;
    problem.table = options.table_plane;
    problem.table_z_m = options.table_z_m;
    problem.table_weight = area_scale / options.table_sigma_m;
    if (options.solver == IsometricSolver::kGaussNewton)
      gauss_newton = std::make_unique<detail::GaussNewtonSolver>(problem.mesh, third_order,
                                                                 options.linear_solver);
    solve_grid = make_paper_grid(spec, solve_size.x(), solve_size.y());
    reset();
  }

  void reset() {
    have_solution = false;
    observed.clear();
    nodes.clear();
    state = PaperState{};
    state.kind = ModelKind::kIsometric;
    const Eigen::Vector2i out_size = grid_size_for(layout, 4);
    state.surface = make_paper_grid(layout.spec(), out_size.x(), out_size.y());
    for (const markers::PlacedMarker& m : layout.markers())
      state.markers.push_back({m.id, false, Pose3::Identity()});
    std::sort(state.markers.begin(), state.markers.end(),
              [](const MarkerState& a, const MarkerState& b) { return a.id < b.id; });
    fill_markers(state.surface);
    state.world_T_sheet = sheet_frame(state.surface, layout.spec());
    state.face_up = face_up(state.world_T_sheet);
    stats = {};
  }

  bool on_paper(const Eigen::Vector2d& p) const {
    constexpr double kSlackMm = 0.5;
    return p.allFinite() && p.x() >= -kSlackMm && p.y() >= -kSlackMm &&
           p.x() <= layout.spec().width_mm + kSlackMm &&
           p.y() <= layout.spec().height_mm + kSlackMm;
  }

  // Data terms of this input; the number of rays rejected.
  int collect_data(const ModelInput& input) {
    poses.clear();
    for (const estimation::MarkerPose& pose : input.poses) {
      if (layout.find(pose.marker_id) != nullptr && finite_pose(pose.world_T_marker))
        poses.push_back(&pose);
    }
    problem.rays.clear();
    problem.points.clear();
    ray_ids.clear();
    ray_cameras.clear();
    int rejected = 0;
    for (const DotRay& ray : input.rays) {
      const double norm = ray.direction.norm();
      if (layout.find(ray.marker_id) == nullptr || !on_paper(ray.paper_mm) ||
          !ray.origin_m.allFinite() || !std::isfinite(norm) || !(norm > 1e-9) ||
          !std::isfinite(ray.focal_px) || !(ray.focal_px > 0)) {
        ++rejected;
        continue;
      }
      ray_ids.push_back(ray.marker_id);
      ray_cameras.push_back(std::uint64_t{1} << (ray.camera_index % 64));
      problem.rays.push_back(detail::make_ray_term(detail::stencil_at(problem.mesh, ray.paper_mm),
                                                   ray.origin_m, ray.direction / norm,
                                                   ray.focal_px));
    }
    if (problem.rays.empty()) {
      // No rays: the poses' dots (triangulated or on the pose's plane) are the data.
      for (const estimation::MarkerPose* pose : poses) {
        for (const estimation::EstimatedDot& dot : pose->dots) {
          if (!on_paper(dot.paper_mm) || !dot.world_m.allFinite()) continue;
          problem.points.push_back({detail::stencil_at(problem.mesh, dot.paper_mm), dot.world_m});
        }
      }
    }
    return rejected;
  }

  // The Gaussian-weighted blend (sigma initial_blend_sigma_mm) of the observed marker planes at
  // every node (the soft-max model's idea), into `blend`; with `only` given, also each node's share
  // of the weight of the poses it marks, into `fresh`.
  void blend_of_poses(const std::vector<bool>* only) {
    const int n = problem.mesh.size();
    blend.assign(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
    fresh.assign(static_cast<std::size_t>(n), only == nullptr ? 1.0 : 0.0);
    const double inv_2s2 =
        1.0 / (2.0 * options.initial_blend_sigma_mm * options.initial_blend_sigma_mm);
    d2.resize(poses.size());
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p = problem.mesh.paper_mm(i);
      double nearest = INFINITY;
      for (std::size_t k = 0; k < poses.size(); ++k) {
        const markers::PlacedMarker* m = layout.find(poses[k]->marker_id);
        d2[k] = (p - Eigen::Vector2d(m->center_mm.x, m->center_mm.y)).squaredNorm();
        nearest = std::min(nearest, d2[k]);
      }
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double total = 0.0, marked = 0.0;
      for (std::size_t k = 0; k < poses.size(); ++k) {
        const markers::PlacedMarker* m = layout.find(poses[k]->marker_id);
        const double w = std::exp(-(d2[k] - nearest) * inv_2s2);
        const Eigen::Vector3d local((p.x() - m->center_mm.x) * 1e-3,
                                    (p.y() - m->center_mm.y) * 1e-3, 0.0);
        sum += w * (poses[k]->world_T_marker * local);
        total += w;
        if (only != nullptr && (*only)[k]) marked += w;
      }
      const auto slot = static_cast<std::size_t>(i);
      blend[slot] = sum / total;
      if (only != nullptr) fresh[slot] = marked / total;
    }
  }

  // The first frame's shape: the blend of the marker poses, so that Gauss-Newton starts near the
  // sheet.
  void initial_shape() {
    blend_of_poses(nullptr);
    nodes = blend;
  }

  // The observed markers the current nodes disagree with (their rays' reprojection error, or
  // without rays their pose's centre), into `surprising`; their number.
  int find_surprising() {
    // Per marker slot: sum of squared reprojection errors (px^2) of its rays, and their count.
    marker_error_px2.assign(state.markers.size(), 0.0);
    marker_rays.assign(state.markers.size(), 0);
    for (std::size_t j = 0; j < problem.rays.size(); ++j) {
      const detail::RayTerm& t = problem.rays[j];
      const Eigen::Vector3d v = geometry::interpolate(t.at, nodes) - t.origin_m;
      const double depth = t.direction.dot(v);
      const std::size_t slot = marker_slot(ray_ids[j]);
      // Behind the camera or at it: as wrong as it gets.
      const double e2 = depth > detail::kMinRayDepthM
                            ? t.focal_px * t.focal_px *
                                  (std::pow(t.u1.dot(v), 2) + std::pow(t.u2.dot(v), 2)) /
                                  (depth * depth)
                            : INFINITY;
      marker_error_px2[slot] += e2;
      ++marker_rays[slot];
    }
    surprising.assign(poses.size(), false);
    int count = 0;
    for (std::size_t k = 0; k < poses.size(); ++k) {
      const std::size_t slot = marker_slot(poses[k]->marker_id);
      bool off = false;
      if (marker_rays[slot] > 0) {
        off =
            !(marker_error_px2[slot] <= options.reseed_px * options.reseed_px * marker_rays[slot]);
      } else {
        const markers::PlacedMarker* m = layout.find(poses[k]->marker_id);
        off =
            !((solve_point(Eigen::Vector2d(m->center_mm.x, m->center_mm.y)) - poses[k]->center_m())
                  .norm() <= options.reseed_distance_m);
      }
      if (off) {
        surprising[k] = true;
        ++count;
      }
    }
    return count;
  }

  // The nodes near the surprising markers blended towards the poses, by their share of those
  // markers' kernel weight (fresh).
  void blend_towards_poses() {
    blend_of_poses(&surprising);
    for (std::size_t i = 0; i < nodes.size(); ++i)
      nodes[i] = (1.0 - fresh[i]) * nodes[i] + fresh[i] * blend[i];
  }

  // Prior and bending memory of the solve from the current nodes: memory where the previous shape
  // holds, a weak pull where the nodes start afresh (fresh) or were never observed.
  void set_memory() {
    problem.prior_m = nodes;
    problem.prior_weight.resize(nodes.size());
    memory.resize(nodes.size());
    observed.resize(nodes.size(), 0);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const double kept = std::popcount(observed[i]) >= 2 ? 1.0 - fresh[i] : 0.0;
      problem.prior_weight[i] = area_scale * (kept / options.prior_sigma_m +
                                              (1.0 - kept) / options.initial_prior_sigma_m);
      memory[i] = options.shape_memory * kept;
    }
    detail::set_smoothness_reference(problem, nodes, memory);
  }

  detail::SolveResult solve(int iterations) {
    detail::SolveResult result;
    try {
      result = options.solver == IsometricSolver::kCeres
                   ? detail::solve_with_ceres(problem, nodes, iterations, options.step_tolerance_m)
                   : gauss_newton->solve(problem, nodes, iterations, options.step_tolerance_m);
    } catch (const std::exception&) {
      result.ok = false;
    }
    result.ok = result.ok && std::all_of(nodes.begin(), nodes.end(),
                                         [](const Eigen::Vector3d& x) { return x.allFinite(); });
    return result;
  }

  std::size_t marker_slot(int id) const {
    return static_cast<std::size_t>(
        std::lower_bound(state.markers.begin(), state.markers.end(), id,
                         [](const MarkerState& m, int i) { return m.id < i; }) -
        state.markers.begin());
  }

  // The previous solution moved rigidly with the observed marker centres: from where the same
  // markers were observed last time when three or more were, else from where the model had them.
  // (Observed centres are biased a little off a bent surface; moving the model by their difference
  // from its own centres would shift the hidden part by that bias at every update.)
  void warm_shape() {
    model_centres.clear();
    observed_centres.clear();
    for (const estimation::MarkerPose* pose : poses) {
      const Eigen::Vector3d& last = last_observed[marker_slot(pose->marker_id)];
      if (!last.allFinite()) continue;
      model_centres.push_back(last);
      observed_centres.push_back(pose->center_m());
    }
    if (model_centres.size() < 3) {
      model_centres.clear();
      observed_centres.clear();
    }
    if (model_centres.empty()) {
      for (const estimation::MarkerPose* pose : poses) {
        const markers::PlacedMarker* m = layout.find(pose->marker_id);
        model_centres.push_back(solve_point(Eigen::Vector2d(m->center_mm.x, m->center_mm.y)));
        observed_centres.push_back(pose->center_m());
      }
    }
    const Pose3 centres_motion = rigid_alignment(model_centres, observed_centres);
    const Pose3 motion = refine_motion(centres_motion);
    motion_applied = motion;
    for (Eigen::Vector3d& x : nodes)
      x = motion * x;
  }

  // The rigid motion of the previous shape that best fits this update's rays (Huber-weighted
  // reprojection error, Gauss-Newton on a left perturbation), from `initial`. The marker centres
  // alone are too few and too noisy where most of the sheet is hidden: with 7 of 30 markers seen,
  // their noise swung the hidden part of a still, flat sheet by 1-3 mm from update to update.
  Pose3 refine_motion(const Pose3& initial) {
    if (problem.rays.size() < 6) return initial;
    ray_points.resize(problem.rays.size());
    for (std::size_t j = 0; j < problem.rays.size(); ++j)
      ray_points[j] = geometry::interpolate(problem.rays[j].at, nodes);
    const double k = options.huber_px, k2 = k * k;
    const auto cost_of = [&](const Pose3& t) {
      double cost = 0.0;
      for (std::size_t j = 0; j < problem.rays.size(); ++j) {
        const detail::RayTerm& ray = problem.rays[j];
        const Eigen::Vector3d v = t * ray_points[j] - ray.origin_m;
        const double depth = ray.direction.dot(v);
        if (!(depth > detail::kMinRayDepthM)) continue;
        const double f = ray.focal_px / depth;
        cost +=
            detail::huber_rho(f * f * (std::pow(ray.u1.dot(v), 2) + std::pow(ray.u2.dot(v), 2)), k);
      }
      return cost;
    };
    Pose3 motion = initial;
    double cost = cost_of(motion);
    for (int it = 0; it < options.motion_iterations; ++it) {
      Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
      for (std::size_t j = 0; j < problem.rays.size(); ++j) {
        const detail::RayTerm& ray = problem.rays[j];
        const Eigen::Vector3d p = motion * ray_points[j];
        const Eigen::Vector3d v = p - ray.origin_m;
        const double depth = ray.direction.dot(v);
        if (!(depth > detail::kMinRayDepthM)) continue;
        const double a1 = ray.u1.dot(v), a2 = ray.u2.dot(v), f = ray.focal_px / depth;
        const double r1 = f * a1, r2 = f * a2, e2 = r1 * r1 + r2 * r2;
        const double w = e2 <= k2 ? 1.0 : k / std::sqrt(e2);
        // d(point)/d(rotation, translation) of p -> p + omega x p + delta.
        Eigen::Matrix<double, 3, 6> dp;
        dp.leftCols<3>() << 0, p.z(), -p.y(), -p.z(), 0, p.x(), p.y(), -p.x(), 0;
        dp.rightCols<3>().setIdentity();
        Eigen::Matrix<double, 2, 6> j6;
        j6.row(0) = f * (ray.u1 - (a1 / depth) * ray.direction).transpose() * dp;
        j6.row(1) = f * (ray.u2 - (a2 / depth) * ray.direction).transpose() * dp;
        h += w * j6.transpose() * j6;
        g += w * j6.transpose() * Eigen::Vector2d(r1, r2);
      }
      const Eigen::Matrix<double, 6, 1> step = h.ldlt().solve(-g);
      if (!step.allFinite()) break;
      const double angle = step.head<3>().norm();
      Pose3 delta = Pose3::Identity();
      if (angle > 0) delta.linear() = Eigen::AngleAxisd(angle, step.head<3>() / angle).matrix();
      delta.translation() = step.tail<3>();
      const Pose3 trial = delta * motion;
      const double trial_cost = cost_of(trial);
      if (!(trial_cost < cost)) break;
      motion = trial;
      cost = trial_cost;
      if (step.tail<3>().norm() + angle * 0.3 < options.step_tolerance_m) break;
    }
    return motion;
  }

  Eigen::Vector3d solve_point(const Eigen::Vector2d& paper_mm) const {
    return geometry::interpolate(detail::stencil_at(problem.mesh, paper_mm), nodes);
  }

  void fill_markers(const SurfaceGrid& grid) {
    for (MarkerState& ms : state.markers) {
      const markers::PlacedMarker* m = layout.find(ms.id);
      const Eigen::Vector2d c(m->center_mm.x, m->center_mm.y);
      const Eigen::Vector2d hx(0.5 * m->width_mm, 0.0), hy(0.0, 0.5 * m->height_mm);
      const Eigen::Vector3d dx = surface_point_m(grid, c + hx) - surface_point_m(grid, c - hx);
      const Eigen::Vector3d dy = surface_point_m(grid, c + hy) - surface_point_m(grid, c - hy);
      const Eigen::Vector3d ex = dx.normalized();
      const Eigen::Vector3d ez = ex.cross(dy).normalized();
      Pose3 pose = Pose3::Identity();
      pose.linear().col(0) = ex;
      pose.linear().col(1) = ez.cross(ex);
      pose.linear().col(2) = ez;
      pose.translation() = surface_point_m(grid, c);
      if (pose.matrix().allFinite()) ms.world_T_marker = pose;
    }
  }

  void fill_state(const ModelInput& input) {
    SurfaceGrid& out = state.surface;
    if (same_grid) {
      out.nodes_m = nodes;
    } else {
      solve_grid.nodes_m = nodes;
      for (std::size_t i = 0; i < out.nodes_m.size(); ++i)
        out.nodes_m[i] = surface_point_m(solve_grid, out.paper_mm[i]);
    }
    update_normals(out);
    for (MarkerState& ms : state.markers)
      ms.seen = false;
    const auto mark_seen = [&](int id) {
      const auto it = std::lower_bound(state.markers.begin(), state.markers.end(), id,
                                       [](const MarkerState& m, int i) { return m.id < i; });
      if (it != state.markers.end() && it->id == id) it->seen = true;
    };
    // Seen: in the input, as a pose or through rays only.
    for (const estimation::MarkerPose* pose : poses)
      mark_seen(pose->marker_id);
    for (int id : ray_ids)
      mark_seen(id);
    fill_markers(out);
    state.world_T_sheet = sheet_frame(out, layout.spec());
    state.face_up = face_up(state.world_T_sheet);
    double sum = 0.0;
    for (const estimation::MarkerPose* pose : poses) {
      const auto it = std::lower_bound(state.markers.begin(), state.markers.end(), pose->marker_id,
                                       [](const MarkerState& m, int id) { return m.id < id; });
      sum += (it->world_T_marker.translation() - pose->center_m()).squaredNorm();
    }
    state.residual_rms_m = poses.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(poses.size()));
    state.data_time_s = input.time_s;
    state.initialised = true;
    state.stale = false;
    ++state.updates;
  }

  double data_rms_px() const {
    double sum = 0.0;
    int count = 0;
    for (const detail::RayTerm& t : problem.rays) {
      const Eigen::Vector3d v = geometry::interpolate(t.at, nodes) - t.origin_m;
      const double s = t.direction.dot(v);
      if (!(s > detail::kMinRayDepthM)) continue;
      sum +=
          t.focal_px * t.focal_px * (std::pow(t.u1.dot(v), 2) + std::pow(t.u2.dot(v), 2)) / (s * s);
      ++count;
    }
    return count > 0 ? std::sqrt(sum / count) : 0.0;
  }

  // Which nodes this solve's data constrained (through their cells); nodes started afresh forget.
  void mark_observed() {
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      if (fresh[i] > 0.5) observed[i] = 0;
    }
    for (std::size_t j = 0; j < problem.rays.size(); ++j) {
      const detail::RayTerm& t = problem.rays[j];
      for (int k = 0; k < 4; ++k)
        if (t.at.weight[k] > 0.25)
          observed[static_cast<std::size_t>(t.at.node[k])] |= ray_cameras[j];
    }
    // Points (poses' dots, no rays) are 3D already: as good as two views.
    for (const detail::PointTerm& t : problem.points) {
      for (int k = 0; k < 4; ++k)
        if (t.at.weight[k] > 0.25) observed[static_cast<std::size_t>(t.at.node[k])] |= 3u;
    }
  }

  // True when this update's rays reach a node that no camera, or only one, had seen.
  bool support_grows() const {
    for (std::size_t j = 0; j < problem.rays.size(); ++j) {
      const detail::RayTerm& t = problem.rays[j];
      for (int k = 0; k < 4; ++k) {
        if (!(t.at.weight[k] > 0.25)) continue;
        const std::uint64_t seen_by = observed[static_cast<std::size_t>(t.at.node[k])];
        if (std::popcount(seen_by) < 2 &&
            std::popcount(seen_by | ray_cameras[j]) > std::popcount(seen_by))
          return true;
      }
    }
    return false;
  }

  // When support grows: the nodes fewer than two cameras had seen started again from the blend
  // of this update's marker poses (the shape the markers now show) and solved cold; kept when it
  // explains the rays at least about as well (a far-off region cannot be pulled in by rays under
  // the Huber loss: on a 12 cm trough the first camera's guess stayed 9 mm RMS off). Iterations.
  int restart_weakly_held() {
    warm_nodes = nodes;
    const double grown_cost = detail::data_cost(problem, nodes);
    blend_of_poses(nullptr);
    bool any = false;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      fresh[i] = std::popcount(observed[i]) < 2 ? 1.0 : 0.0;
      if (fresh[i] > 0) nodes[i] = blend[i], any = true;
    }
    int iterations = 0;
    if (any) {
      set_memory();
      const detail::SolveResult again = solve(options.cold_iterations);
      iterations = again.iterations;
      constexpr double kTolerance = 1.05;  // rays fit as well; the rim beyond them is the shape's
      if (!(again.ok && detail::data_cost(problem, nodes) <= kTolerance * grown_cost))
        nodes = warm_nodes;
    }
    fresh.assign(nodes.size(), 0.0);
    return iterations;
  }

  // After a cold solve: the passes a still sheet filmed again would make (memory of the pass
  // before, warm iterations) until the nodes stop moving; a failed pass is undone. Iterations.
  int settle_cold_start() {
    int iterations = 0;
    fresh.assign(nodes.size(), 0.0);
    for (int pass = 0; pass < options.cold_settle_passes; ++pass) {
      warm_nodes = nodes;
      set_memory();
      const detail::SolveResult r = solve(options.warm_iterations);
      if (!r.ok) {
        nodes = warm_nodes;
        break;
      }
      iterations += r.iterations;
      double moved = 0.0;
      for (std::size_t i = 0; i < nodes.size(); ++i)
        moved = std::max(moved, (nodes[i] - warm_nodes[i]).norm());
      if (moved <= options.cold_settle_tolerance_m) break;
    }
    return iterations;
  }

  const PaperState& update(const ModelInput& raw) {
    const Clock::time_point start = Clock::now();
    const ModelInput input =
        with_single_view_depths(raw, layout, fused_poses, options.single_view_depth);
    const int rejected = collect_data(input);
    const bool usable = (!problem.rays.empty() || !problem.points.empty()) &&
                        (have_solution || !poses.empty()) && std::isfinite(input.time_s);
    if (!usable) {
      stats.rays_rejected = rejected;
      state.stale = true;
      state.update_duration_s = seconds_since(start);
      return state;
    }
    before = nodes;
    const bool warm = have_solution;
    const Clock::time_point solve_start = Clock::now();
    detail::SolveResult result;
    bool grows = false;
    int reseeded = 0;
    stats.reseeds_rejected = 0;
    if (!warm) {
      initial_shape();  // fresh everywhere
      set_memory();
      result = solve(options.cold_iterations);
    } else {
      warm_shape();
      fresh.assign(nodes.size(), 0.0);
      set_memory();
      // Nodes this update sees from a second camera (or at all) for the first time were weakly
      // held: solve them to convergence, as a cold start, rather than creep over many updates.
      grows = support_grows();
      result = solve(grows ? options.cold_iterations : options.warm_iterations);
      if (grows && result.ok) result.iterations += restart_weakly_held();
      // Where the warm solution still disagrees with observed markers, the memory holds a wrong
      // shape: start those regions afresh, and keep that solution if it explains the data better.
      const int count = result.ok ? find_surprising() : 0;
      if (count > 0) {
        warm_nodes = nodes;
        const double warm_cost = detail::data_cost(problem, nodes);
        blend_towards_poses();
        set_memory();
        const detail::SolveResult again = solve(options.cold_iterations);
        if (again.ok && detail::data_cost(problem, nodes) < warm_cost) {
          reseeded = count;
          result.iterations += again.iterations;
          result.final_cost = again.final_cost;
        } else {
          nodes = warm_nodes;
          fresh.assign(nodes.size(), 0.0);
          stats.reseeds_rejected = count;
        }
      }
    }
    if (!result.ok) {
      nodes = before;
      state.stale = true;
      state.update_duration_s = seconds_since(start);
      return state;
    }
    have_solution = true;
    mark_observed();
    if (!warm || grows) result.iterations += settle_cold_start();
    last_observed.assign(state.markers.size(), Eigen::Vector3d::Constant(NAN));
    for (const estimation::MarkerPose* pose : poses)
      last_observed[marker_slot(pose->marker_id)] = pose->center_m();
    stats.warm = warm;
    stats.markers_reseeded = reseeded;
    stats.support_grew = grows;
    stats.nodes_weakly_held = static_cast<int>(std::count_if(
        observed.begin(), observed.end(), [](std::uint64_t s) { return std::popcount(s) < 2; }));
    stats.motion_m = warm ? motion_applied.translation().norm() : 0.0;
    stats.motion_deg =
        warm ? Eigen::AngleAxisd(motion_applied.linear()).angle() * 180.0 / M_PI : 0.0;
    stats.iterations = result.iterations;
    stats.rays_used = static_cast<int>(problem.rays.size());
    stats.rays_rejected = rejected;
    stats.points_used = static_cast<int>(problem.points.size());
    stats.initial_cost = result.initial_cost;
    stats.final_cost = result.final_cost;
    stats.data_rms_px = data_rms_px();
    stats.solve_duration_s = seconds_since(solve_start);
    fill_state(input);
    state.update_duration_s = seconds_since(start);
    return state;
  }
};

IsometricModel::IsometricModel(const markers::SheetLayout& layout, IsometricOptions options)
    : impl_(std::make_unique<Impl>(layout, options)) {}
IsometricModel::~IsometricModel() = default;

const PaperState& IsometricModel::update(const ModelInput& input) {
  return impl_->update(input);
}
const PaperState& IsometricModel::state() const {
  return impl_->state;
}
void IsometricModel::reset() {
  impl_->reset();
}
const IsometricOptions& IsometricModel::options() const {
  return impl_->options;
}
const IsometricSolveStats& IsometricModel::last_solve() const {
  return impl_->stats;
}

}  // namespace papertrack::models
