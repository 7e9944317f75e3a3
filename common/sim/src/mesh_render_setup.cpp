#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "mesh_render_internal.hpp"

namespace papertrack::sim::detail {

// The render mesh: the world's cells subdivided to at most max_cell_mm, vertices on the world's
// bilinear surface (SheetMesh::point_m), projected with the lens distortion.
void build_vertices(Frame& f, const SheetMesh& mesh) {
  const auto subdivisions = [&](double cell_mm) {
    return std::max(1, static_cast<int>(std::ceil(cell_mm / f.options.max_cell_mm - 1e-9)));
  };
  const int sub_x = subdivisions(mesh.width_mm / (mesh.cols - 1));
  const int sub_y = subdivisions(mesh.height_mm / (mesh.rows - 1));
  const bool whole_cells = sub_x == 1 && sub_y == 1;
  f.vc = (mesh.cols - 1) * sub_x + 1;
  f.vr = (mesh.rows - 1) * sub_y + 1;
  f.cc = f.vc - 1;
  f.cr = f.vr - 1;
  f.du_mm = mesh.width_mm / f.cc;
  f.dv_mm = mesh.height_mm / f.cr;
  auto& vertices = f.s.vertices;
  vertices.resize(static_cast<std::size_t>(f.vc) * f.vr);
  for (int j = 0; j < f.vr; ++j)
    for (int i = 0; i < f.vc; ++i) {
      Vertex& v = vertices[f.vertex_index(i, j)];
      // Without subdivision the vertices are the world's nodes (point_m gives them too).
      const Eigen::Vector3d world =
          whole_cells ? mesh.node(i, j) : mesh.point_m(i * f.du_mm, j * f.dv_mm);
      v.camera_m = f.R * world + f.T;
      const double z = v.camera_m.z();
      v.ok = false;
      if (!(z > kNearPlane_m)) continue;
      const double x = v.camera_m.x() / z, y = v.camera_m.y() / z;
      // Beyond the one-to-one zone of the distortion, points fold back into the image.
      if (!(length2d(x, y) < 0.98 * f.max_radius)) continue;
      const Eigen::Vector2d pixel = f.camera.distort_and_scale({x, y});
      v.px = pixel.x();
      v.py = pixel.y();
      v.inv_z = 1.0 / z;
      v.ok = true;
    }
  // Smooth shading normals from the neighbouring vertices (the front side: minus paper z), so
  // that a bent sheet shades without facets; which face is seen is decided per triangle.
  for (int j = 0; j < f.vr; ++j)
    for (int i = 0; i < f.vc; ++i) {
      Vertex& v = vertices[f.vertex_index(i, j)];
      const Eigen::Vector3d along_x =
          vertices[f.vertex_index(std::min(i + 1, f.vc - 1), j)].camera_m -
          vertices[f.vertex_index(std::max(i - 1, 0), j)].camera_m;
      const Eigen::Vector3d along_y =
          vertices[f.vertex_index(i, std::min(j + 1, f.vr - 1))].camera_m -
          vertices[f.vertex_index(i, std::max(j - 1, 0))].camera_m;
      Eigen::Vector3d n = -along_x.cross(along_y);
      const double norm = n.norm();
      n = norm > 0 ? Eigen::Vector3d(n / norm) : f.up;
      const double n_dot_l = n.dot(f.shading.light_camera);
      v.gain_front = f.shading.gain(n_dot_l);
      v.gain_back = f.shading.gain(-n_dot_l);
    }
}

// Two triangles per cell, slot 2 (j cc + i) + k; k = 0: (00, 10, 11), k = 1: (00, 11, 01).
void setup_triangles(Frame& f) {
  auto& triangles = f.s.triangles;
  triangles.resize(static_cast<std::size_t>(2) * f.cc * f.cr);
  f.s.triangle_state.assign(triangles.size(), 0);
  const double tpm = f.tex.texels_per_mm;
  constexpr int kCorners[2][3][2] = {{{0, 0}, {1, 0}, {1, 1}}, {{0, 0}, {1, 1}, {0, 1}}};
  for (int j = 0; j < f.cr; ++j)
    for (int i = 0; i < f.cc; ++i)
      for (int k = 0; k < 2; ++k) {
        Triangle& tri = triangles[static_cast<std::size_t>(2) * (j * f.cc + i) + k];
        tri.drawn = false;
        const Vertex* v[3];
        double paper_u[3], paper_v[3];
        bool ok = true;
        for (int c = 0; c < 3; ++c) {
          const int vi = i + kCorners[k][c][0], vj = j + kCorners[k][c][1];
          tri.v[c] = static_cast<int>(f.vertex_index(vi, vj));
          v[c] = &f.s.vertices[f.vertex_index(vi, vj)];
          paper_u[c] = vi * f.du_mm;
          paper_v[c] = vj * f.dv_mm;
          ok = ok && v[c]->ok;
        }
        if (!ok) continue;
        ++f.stats.triangles;
        // Both triangles run counter-clockwise in paper (x, y), so this is minus paper z: the
        // front face is seen when the camera (the origin) is on its side.
        const Eigen::Vector3d front_normal =
            -(v[1]->camera_m - v[0]->camera_m).cross(v[2]->camera_m - v[0]->camera_m);
        tri.front = front_normal.dot(-v[0]->camera_m) > 0;
        const double area2 = (v[1]->px - v[0]->px) * (v[2]->py - v[0]->py) -
                             (v[1]->py - v[0]->py) * (v[2]->px - v[0]->px);
        if (!(std::abs(area2) > 1e-10)) continue;
        const double min_x = std::min({v[0]->px, v[1]->px, v[2]->px});
        const double max_x = std::max({v[0]->px, v[1]->px, v[2]->px});
        const double min_y = std::min({v[0]->py, v[1]->py, v[2]->py});
        const double max_y = std::max({v[0]->py, v[1]->py, v[2]->py});
        const cv::Rect reach(cv::Point(static_cast<int>(std::floor(min_x)) - 1,
                                       static_cast<int>(std::floor(min_y)) - 1),
                             cv::Point(static_cast<int>(std::ceil(max_x)) + 2,
                                       static_cast<int>(std::ceil(max_y)) + 2));
        if ((reach & f.image).empty()) continue;
        tri.drawn = true;
        f.s.triangle_state[static_cast<std::size_t>(2) * (j * f.cc + i) + k] =
            static_cast<std::uint8_t>(kDrawn | (tri.front ? kFront : 0));
        ++f.stats.triangles_drawn;
        f.add_box(reach);
        tri.min_x = static_cast<float>(min_x), tri.max_x = static_cast<float>(max_x);
        tri.min_y = static_cast<float>(min_y), tri.max_y = static_cast<float>(max_y);
        tri.x0 = std::max(0, static_cast<int>(std::ceil(min_x)));
        tri.x1 = std::min(f.size.width - 1, static_cast<int>(std::floor(max_x)));
        tri.y0 = std::max(0, static_cast<int>(std::ceil(min_y)));
        tri.y1 = std::min(f.size.height - 1, static_cast<int>(std::floor(max_y)));
        // Planes over offsets from the origin, set up in double, kept in float.
        const double ox = std::floor(min_x), oy = std::floor(min_y);
        tri.ox = static_cast<float>(ox);
        tri.oy = static_cast<float>(oy);
        const double inv_area2 = 1.0 / area2;
        Plane lambda[3];
        for (int c = 0; c < 3; ++c) {
          const Vertex& a = *v[(c + 1) % 3];
          const Vertex& b = *v[(c + 2) % 3];
          lambda[c].a = -(b.py - a.py) * inv_area2;
          lambda[c].b = (b.px - a.px) * inv_area2;
          lambda[c].c = -(lambda[c].a * (a.px - ox) + lambda[c].b * (a.py - oy));
        }
        const auto plane_of = [&](const double value[3]) {
          Plane p;
          for (int c = 0; c < 3; ++c) {
            p.a += lambda[c].a * value[c];
            p.b += lambda[c].b * value[c];
            p.c += lambda[c].c * value[c];
          }
          return p;
        };
        const auto to_float = [](const Plane& p) {
          return PlaneF{static_cast<float>(p.a), static_cast<float>(p.b), static_cast<float>(p.c)};
        };
        double w[3], u[3], t[3], g[3];
        for (int c = 0; c < 3; ++c) {
          w[c] = v[c]->inv_z;
          const double texel_u = (tri.front ? paper_u[c] : f.tex.spec.width_mm - paper_u[c]) * tpm;
          u[c] = texel_u * w[c];
          t[c] = paper_v[c] * tpm * w[c];
          g[c] = (tri.front ? v[c]->gain_front : v[c]->gain_back) * w[c];
        }
        const Plane pw = plane_of(w), pu = plane_of(u), pt = plane_of(t);
        for (int c = 0; c < 3; ++c) {
          tri.lambda[c] = to_float(lambda[c]);
          tri.inverse_a[c] = tri.lambda[c].a != 0 ? 1.0f / tri.lambda[c].a : 0.0f;
        }
        tri.w = to_float(pw);
        tri.u = to_float(pu);
        tri.t = to_float(pt);
        tri.g = to_float(plane_of(g));
        // The pixel's footprint on the paper, from the Jacobian at the centroid: a box with the
        // footprint's extent (its standard deviation) along each texture axis.
        const double cx = (v[0]->px + v[1]->px + v[2]->px) / 3 - ox;
        const double cy = (v[0]->py + v[1]->py + v[2]->py) / 3 - oy;
        const double wc = pw(cx, cy), uc = pu(cx, cy) / wc, tc = pt(cx, cy) / wc;
        tri.half_u = static_cast<float>(0.5 * length2d(pu.a - uc * pw.a, pu.b - uc * pw.b) / wc);
        tri.half_v = static_cast<float>(0.5 * length2d(pt.a - tc * pw.a, pt.b - tc * pw.b) / wc);
      }
}

// The capsules in camera coordinates with their pixel boxes, nearest first (so that the pixels
// they hide are skipped early; their anti-aliased outlines are blended farthest first).
void setup_capsules(Frame& f, const WorldState& world) {
  auto& capsules = f.s.capsules;
  capsules.clear();
  std::vector<double> distance;
  for (const HandShape& hand : world.hands)
    for (const Capsule& c : hand.parts) {
      CameraCapsule k;
      k.a = f.R * c.a_m + f.T;
      k.ba = f.R * c.b_m + f.T - k.a;
      k.baba = k.ba.squaredNorm();
      k.r = c.radius_m;
      k.r2 = c.radius_m * c.radius_m;
      k.inv_r = 1.0 / c.radius_m;
      k.baoa = -k.ba.dot(k.a);
      k.C = k.baba * k.a.squaredNorm() - k.baoa * k.baoa - k.r2 * k.baba;
      k.reach = std::max(k.a.norm(), (k.a + k.ba).norm()) + k.r;
      k.w_max = static_cast<float>(
          1.0 / std::max(kNearPlane_m, std::min(k.a.z(), k.a.z() + k.ba.z()) - k.r));
      k.grey = static_cast<float>(hand.grey);
      const Eigen::Vector3d lo = k.a.cwiseMin(k.a + k.ba).array() - k.r;
      const Eigen::Vector3d hi = k.a.cwiseMax(k.a + k.ba).array() + k.r;
      if (!(hi.z() > kNearPlane_m)) continue;  // behind the camera
      cv::Rect box = f.image;
      if (lo.z() > kNearPlane_m) {
        // Points along its bounding box's twelve edges, close enough that the distortion bends
        // none of the straight pieces between them by a noticeable part of a pixel.
        double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
        bool bounded = true;
        constexpr int kSteps = 8;
        for (int e = 0; e < 12 && bounded; ++e) {
          const int axis = e / 4, other1 = (axis + 1) % 3, other2 = (axis + 2) % 3;
          for (int q = 0; q <= kSteps && bounded; ++q) {
            Eigen::Vector3d p;
            p[axis] = lo[axis] + (hi[axis] - lo[axis]) * q / kSteps;
            p[other1] = (e & 1) ? hi[other1] : lo[other1];
            p[other2] = (e & 2) ? hi[other2] : lo[other2];
            const double x = p.x() / p.z(), y = p.y() / p.z();
            bounded = length2d(x, y) < 0.98 * f.max_radius;
            if (!bounded) break;
            const Eigen::Vector2d px = f.camera.distort_and_scale({x, y});
            x0 = std::min(x0, px.x());
            x1 = std::max(x1, px.x());
            y0 = std::min(y0, px.y());
            y1 = std::max(y1, px.y());
          }
        }
        if (bounded) {
          const auto clamp_x = [&](double x) { return std::clamp(x, -4.0, f.size.width + 4.0); };
          const auto clamp_y = [&](double y) { return std::clamp(y, -4.0, f.size.height + 4.0); };
          box = cv::Rect(cv::Point(static_cast<int>(std::floor(clamp_x(x0))) - 2,
                                   static_cast<int>(std::floor(clamp_y(y0))) - 2),
                         cv::Point(static_cast<int>(std::ceil(clamp_x(x1))) + 3,
                                   static_cast<int>(std::ceil(clamp_y(y1))) + 3));
        }
      }
      k.box = box & f.image;
      if (k.box.empty()) continue;
      f.add_box(k.box);
      capsules.push_back(k);
      distance.push_back((k.a + 0.5 * k.ba).norm());
    }
  std::vector<std::size_t> order(capsules.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return distance[a] < distance[b]; });
  std::vector<CameraCapsule> sorted;
  sorted.reserve(capsules.size());
  for (const std::size_t i : order)
    sorted.push_back(capsules[i]);
  capsules.swap(sorted);
  f.stats.capsules_drawn = static_cast<int>(capsules.size());
}

}  // namespace papertrack::sim::detail
