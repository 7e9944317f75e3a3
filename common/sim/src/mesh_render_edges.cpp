#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "mesh_render_internal.hpp"

namespace papertrack::sim::detail {

// The pixels where the sheet's image is discontinuous: those its outline and its silhouettes
// (edges between triangles facing the camera and facing away) cross, walked at half-pixel steps.
void collect_edges(Frame& f) {
  auto& s = f.s;
  s.edges.clear();
  const auto mark = [&](int x, int y, int hint) {
    if (!f.in_buffer(x, y)) return;
    std::uint8_t& flag = s.flag.ptr<std::uint8_t>(y)[x];
    if (flag) return;
    flag = 1;
    s.edges.push_back({x, y, hint});
  };
  const auto& state = s.triangle_state;
  for (std::size_t slot = 0; slot < state.size(); ++slot) {
    if (!(state[slot] & kDrawn)) continue;
    int next[3];
    f.neighbours(static_cast<int>(slot), next);
    for (int e = 0; e < 3; ++e) {
      if (next[e] >= 0 && state[next[e]] == state[slot]) continue;  // drawn, facing the same way
      const Triangle& tri = s.triangles[slot];
      const Vertex& a = s.vertices[tri.v[e]];
      const Vertex& b = s.vertices[tri.v[(e + 1) % 3]];
      const int steps = static_cast<int>(std::ceil(length2d(b.px - a.px, b.py - a.py) / 0.5)) + 1;
      for (int q = 0; q <= steps; ++q) {
        const double k = double(q) / steps;
        mark(static_cast<int>(std::lround(a.px + k * (b.px - a.px))),
             static_cast<int>(std::lround(a.py + k * (b.py - a.py))), static_cast<int>(slot));
      }
    }
  }
  f.stats.edge_pixels = static_cast<int>(s.edges.size());
}

// Each edge pixel becomes the mean of n x n sub-pixel samples, each seeing the nearest of the
// triangles around the pixel (and their neighbours), the capsules and the table.
void resample_edges(Frame& f) {
  auto& s = f.s;
  const int n = f.options.edge_samples_per_axis;
  const double inv_n = 1.0 / n;
  // The grid's four corners first: when they and the pixel's centre see the same surface, the
  // pixel is taken as uniform and keeps its centre value.
  auto& order = s.sample_order;
  if (static_cast<int>(order.size()) != n * n) {
    order.clear();
    for (const auto& c :
         {std::pair{0, 0}, std::pair{n - 1, 0}, std::pair{0, n - 1}, std::pair{n - 1, n - 1}})
      if (std::find(order.begin(), order.end(), c) == order.end()) order.push_back(c);
    for (int sy = 0; sy < n; ++sy)
      for (int sx = 0; sx < n; ++sx)
        if (std::find(order.begin(), order.end(), std::pair{sx, sy}) == order.end())
          order.push_back({sx, sy});
  }
  const int corner_count = std::min(4, n * n);
  // A capsule within a pixel: a ray meets it iff it passes its axis closer than the radius, and
  // across one pixel that distance is close to linear (the silhouette curves over many pixels),
  // so the capsule is a half-plane at one depth and one shade, those of its hit deepest inside.
  struct PixelCapsule {
    double f0, fx, fy;  // distance outside the silhouette at the centre, and its change per px
    double w;           // 1 / depth
    float shade;
    int capsule;
  };
  struct Group {  // the samples that see one triangle
    int slot, count;
    double sum_x, sum_y;
  };
  std::array<int, 96> candidates{};
  std::array<PixelCapsule, 32> pixel_capsules{};
  std::array<Group, 16> groups{};
  const auto ray = [&](double x, double y) {
    Eigen::Vector3d d(0, 0, 1);
    f.rays.ray(x, y, d.x(), d.y());
    return d;
  };
  for (const auto& e : s.edges) {
    int count = 0;
    const auto add = [&](int slot) {
      if (slot < 0 || !s.triangles[slot].drawn || !s.triangles[slot].reaches(e.x, e.y) ||
          count >= static_cast<int>(candidates.size()))
        return;
      for (int q = 0; q < count; ++q)
        if (candidates[q] == slot) return;
      candidates[count++] = slot;
    };
    const auto add_with_neighbours = [&](int slot) {
      if (slot < 0) return;
      add(slot);
      int next[3];
      f.neighbours(slot, next);
      for (const int m : next)
        add(m);
    };
    add_with_neighbours(e.hint);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (f.in_buffer(e.x + dx, e.y + dy)) add_with_neighbours(f.id_at(e.x + dx, e.y + dy));

    int capsule_count = 0;
    if (!s.capsules.empty()) {
      const Eigen::Vector3d centre = ray(e.x, e.y);
      const Eigen::Vector3d centre_unit = centre.normalized();
      for (std::size_t c = 0; c < s.capsules.size(); ++c) {
        const CameraCapsule& k = s.capsules[c];
        const cv::Rect& b = k.box;
        if (e.x < b.x - 1 || e.y < b.y - 1 || e.x > b.x + b.width || e.y > b.y + b.height ||
            capsule_count >= static_cast<int>(pixel_capsules.size()))
          continue;
        const double f0 = closest(k, centre_unit).distance - k.r;
        if (f0 > k.reach * f.pixel_angle_bound) continue;
        const double fx = 2 * (closest(k, ray(e.x + 0.5, e.y).normalized()).distance - k.r - f0);
        const double fy = 2 * (closest(k, ray(e.x, e.y + 0.5).normalized()).distance - k.r - f0);
        if (f0 - 0.5 * (std::abs(fx) + std::abs(fy)) > 0) continue;  // misses the whole pixel
        Hit hit;
        Eigen::Vector3d d = ray(e.x + (fx > 0 ? -0.5 : 0.5), e.y + (fy > 0 ? -0.5 : 0.5));
        if (!intersect(k, d, hit) || !f.above_table(d, hit.t)) {
          d = centre;
          if (!intersect(k, d, hit) || !f.above_table(d, hit.t)) continue;
        }
        pixel_capsules[capsule_count++] = {
            f0,
            fx,
            fy,
            1.0 / hit.t,
            k.grey * f.shading.gain(hit.normal.dot(f.shading.light_camera)),
            static_cast<int>(c)};
      }
    }

    const int centre_id = f.id_at(e.x, e.y);
    int group_count = 0, table_count = 0, samples = 0;
    float capsule_sum = 0;
    bool uniform = true;
    for (const auto& [sx, sy] : order) {
      if (samples == corner_count && uniform) break;
      ++samples;
      const double x = e.x - 0.5 + (sx + 0.5) * inv_n, y = e.y - 0.5 + (sy + 0.5) * inv_n;
      double best_w = 0;
      int best = kTable;
      for (int q = 0; q < count; ++q) {
        const Triangle& tri = s.triangles[candidates[q]];
        if (!tri.inside(x, y)) continue;
        const double w = tri.at(tri.w, x, y);
        if (w > best_w) best_w = w, best = candidates[q];
      }
      float best_shade = 0;
      for (int q = 0; q < capsule_count; ++q) {
        const PixelCapsule& pc = pixel_capsules[q];
        if (pc.f0 + pc.fx * (x - e.x) + pc.fy * (y - e.y) > 0 || !(pc.w > best_w)) continue;
        best_w = pc.w;
        best = kFirstCapsule - pc.capsule;
        best_shade = pc.shade;
      }
      uniform = uniform && best == centre_id;
      if (best == kTable) {
        ++table_count;
      } else if (best < 0) {
        capsule_sum += best_shade;
      } else {
        int g = 0;
        while (g < group_count && groups[g].slot != best)
          ++g;
        if (g == group_count) {
          if (group_count == static_cast<int>(groups.size())) {
            g = 0;  // more triangles than a pixel can show: count with the first
          } else {
            groups[group_count++] = {best, 0, 0.0, 0.0};
          }
        }
        ++groups[g].count;
        groups[g].sum_x += x;
        groups[g].sum_y += y;
      }
    }
    if (uniform) continue;
    // Each triangle's share: the texture's mean over a box of its samples' area around their
    // centroid (one look-up instead of one per sample).
    float sum = capsule_sum + static_cast<float>(table_count) * f.table_grey;
    for (int q = 0; q < group_count; ++q) {
      const Group& g = groups[q];
      const Triangle& tri = s.triangles[g.slot];
      const double x = g.sum_x / g.count, y = g.sum_y / g.count;
      const float inv_w = 1.0f / tri.at(tri.w, x, y);
      const float share = static_cast<float>(std::sqrt(double(g.count)) * inv_n);
      sum += static_cast<float>(g.count) * tri.at(tri.g, x, y) * inv_w *
             f.texture_grey(tri, tri.at(tri.u, x, y) * inv_w, tri.at(tri.t, x, y) * inv_w,
                            tri.half_u * share, tri.half_v * share);
    }
    s.frame.ptr<float>(e.y)[e.x] = sum / static_cast<float>(samples) * f.illumination(e.x, e.y);
  }
}

}  // namespace papertrack::sim::detail
