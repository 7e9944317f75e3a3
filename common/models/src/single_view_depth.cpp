#include "papertrack/models/single_view_depth.hpp"

#include <algorithm>
#include <cmath>

namespace papertrack::models {

ModelInput with_single_view_depths(const ModelInput& input, const markers::SheetLayout& layout,
                                   std::vector<estimation::MarkerPose>& poses,
                                   const SingleViewDepthOptions& options) {
  poses.assign(input.poses.begin(), input.poses.end());
  ModelInput out = input;
  out.poses = poses;
  if (!options.enabled) return out;
  const auto centre_mm = [&](int id) -> const markers::Point2* {
    const markers::PlacedMarker* m = layout.find(id);
    return m ? &m->center_mm : nullptr;
  };
  for (std::size_t k = 0; k < poses.size(); ++k) {
    estimation::MarkerPose& pose = poses[k];
    if (pose.source != estimation::PoseSource::kSingleView || pose.cameras_used.size() != 1)
      continue;
    const markers::Point2* c = centre_mm(pose.marker_id);
    if (c == nullptr || !pose.world_T_marker.matrix().allFinite()) continue;
    // The camera: the origin and focal length of this marker's rays from it.
    const DotRay* ray = nullptr;
    for (const DotRay& r : input.rays)
      if (r.marker_id == pose.marker_id && r.camera_index == pose.cameras_used.front()) {
        ray = &r;
        break;
      }
    if (ray == nullptr || !ray->origin_m.allFinite() || !(ray->focal_px > 0)) continue;
    const Eigen::Vector3d o = ray->origin_m;
    const Eigen::Vector3d centre = pose.center_m();
    const double t0 = (centre - o).norm();
    if (!(t0 > 1e-6)) continue;
    const Eigen::Vector3d u = (centre - o) / t0;
    // The pose's own depth sigma from the dots' spread on the paper.
    double spread2 = 0.0;
    for (const estimation::EstimatedDot& d : pose.dots)
      spread2 += (d.paper_mm - Eigen::Vector2d(c->x, c->y)).squaredNorm() * 1e-6;
    const double n = static_cast<double>(std::max<std::size_t>(pose.dots.size(), 1));
    const double spread_m = std::sqrt(spread2 / n);
    if (!(spread_m > 0)) continue;
    const double sigma_pose =
        t0 * t0 * options.pixel_sigma_px / (ray->focal_px * spread_m * std::sqrt(n));
    // Each multi-view neighbour: the two depths where the ray is the paper distance from it
    // (the ray enters and leaves the sphere of that radius about it), and their sigma.
    struct Neighbour {
      double near = 0.0, far = 0.0, sigma = 0.0;
    };
    std::vector<Neighbour> neighbours;
    for (const estimation::MarkerPose& other : input.poses) {
      if (other.source != estimation::PoseSource::kMultiView) continue;
      const markers::Point2* oc = centre_mm(other.marker_id);
      if (oc == nullptr || !other.world_T_marker.matrix().allFinite()) continue;
      const double d_mm = std::hypot(oc->x - c->x, oc->y - c->y);
      if (!(d_mm <= options.max_neighbour_mm)) continue;
      const double d = d_mm * 1e-3;
      const Eigen::Vector3d v = other.center_m() - o;
      const double along = u.dot(v);
      const double root2 = d * d - std::max(0.0, v.squaredNorm() - along * along);
      if (!(root2 > 0)) continue;
      const double root = std::sqrt(root2);
      // sigma = chord sigma / cosine between the chord and the ray.
      const double sigma = options.chord_sigma_m * d / root;
      if (sigma <= options.max_neighbour_sigma_m)
        neighbours.push_back({along - root, along + root, sigma});
    }
    if (neighbours.empty()) continue;
    // Robust cost of a depth: the pose's own term and, per neighbour, its nearer root.
    const auto huber = [](double r) { return r <= 2.0 ? r * r : 4.0 * r - 4.0; };
    const auto cost = [&](double t) {
      double sum = huber(std::abs(t - t0) / sigma_pose);
      for (const Neighbour& nb : neighbours)
        sum += huber(std::min(std::abs(t - nb.near), std::abs(t - nb.far)) / nb.sigma);
      return sum;
    };
    // Start from the best of the candidates (every root and the pose's depth): the roots of a
    // neighbour are both plausible until the others say which.
    double t = t0, best = cost(t0);
    for (const Neighbour& nb : neighbours) {
      for (const double candidate : {nb.near, nb.far}) {
        const double c2 = cost(candidate);
        if (c2 < best) best = c2, t = candidate;
      }
    }
    // Then the Huber-weighted mean of the chosen roots (a few reweightings).
    for (int it = 0; it < 5; ++it) {
      double sw = 0.0, swt = 0.0;
      const auto add = [&](double ti, double si) {
        const double r = std::abs(ti - t) / si;
        const double w = (r <= 2.0 ? 1.0 : 2.0 / r) / (si * si);
        sw += w;
        swt += w * ti;
      };
      add(t0, sigma_pose);
      for (const Neighbour& nb : neighbours)
        add(std::abs(t - nb.near) < std::abs(t - nb.far) ? nb.near : nb.far, nb.sigma);
      t = swt / sw;
    }
    if (!(std::isfinite(t) && t > 0)) continue;
    const Eigen::Vector3d shift = (t - t0) * u;
    pose.world_T_marker.translation() += shift;
    for (estimation::EstimatedDot& d : pose.dots)
      d.world_m += shift;
  }
  return out;
}

}  // namespace papertrack::models
