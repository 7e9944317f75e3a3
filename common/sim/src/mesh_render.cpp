#include "papertrack/sim/mesh_render.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "box_texture.hpp"
#include "papertrack/markers/sheet_render.hpp"
#include "ray_table.hpp"
#include "sensor_noise.hpp"

namespace papertrack::sim {

using detail::BoxTexture;

struct MeshRenderer::Textures {
  markers::SheetSpec spec;
  double texels_per_mm = 0;
  BoxTexture front;  // front.png: texel x = paper x * texels_per_mm
  BoxTexture back;   // back.png, as printed (mirrored): texel x = (W - paper x) * texels_per_mm
};

struct MeshRenderer::RayTable : detail::RayTable {
  using detail::RayTable::RayTable;
};

namespace {

constexpr double kNearPlane_m = 1e-3;
constexpr int kTable = -1;  // id of a pixel that shows the table
// Capsule c has id kFirstCapsule - c; sheet triangles have their slot (>= 0).
constexpr int kFirstCapsule = -2;
constexpr std::uint8_t kDrawn = 1, kFront = 2;

// One render-mesh vertex as this camera sees it.
struct Vertex {
  Eigen::Vector3d camera_m = Eigen::Vector3d::Zero();  // camera coordinates
  double px = 0, py = 0;                               // distorted pixel
  double inv_z = 0;                                    // 1 / depth
  float gain_front = 1, gain_back = 1;
  bool ok = false;  // in front of the camera and inside the distortion's one-to-one zone
};

// sqrt(x^2 + y^2) without std::hypot's care for overflow (the values here are small).
double length2d(double x, double y) {
  return std::sqrt(x * x + y * y);
}

// A plane over the image, p(x, y) = a x + b y + c.
struct Plane {
  double a = 0, b = 0, c = 0;
  double operator()(double x, double y) const { return a * x + b * y + c; }
};
// The same in float, relative to a triangle's origin (compact: a frame holds ~10^4 triangles).
struct PlaneF {
  float a = 0, b = 0, c = 0;
  float operator()(float dx, float dy) const { return a * dx + b * dy + c; }
};

// A render-mesh triangle set up for rasterisation: barycentric coordinates and the attributes
// divided by depth (which are linear in the image, hence perspective-correct) as planes over
// pixel offsets from the triangle's origin.
struct Triangle {
  bool drawn = false;  // set up, not degenerate, near the image
  bool front = true;   // the face the camera sees
  int v[3] = {0, 0, 0};
  float ox = 0, oy = 0;  // origin of the planes, pixels
  PlaneF lambda[3];
  float inverse_a[3] = {0, 0, 0};  // 1 / lambda[c].a (0 where it is 0)
  PlaneF w, u, t, g;  // 1 / depth; texel u, texel v and shading gain, each times 1 / depth
  float half_u = 0, half_v = 0;          // the footprint of one pixel, half-widths in texels
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // pixel centres it may cover, clipped to the image
  float min_x = 0, min_y = 0, max_x = 0, max_y = 0;  // its extent in pixels

  float at(const PlaneF& p, double x, double y) const {
    return p(static_cast<float>(x - ox), static_cast<float>(y - oy));
  }
  bool inside(double x, double y) const {
    // A little tolerance: neighbours overlap on their shared edges rather than leave gaps.
    constexpr float kTolerance = -1e-5f;
    const float dx = static_cast<float>(x - ox), dy = static_cast<float>(y - oy);
    return lambda[0](dx, dy) >= kTolerance && lambda[1](dx, dy) >= kTolerance &&
           lambda[2](dx, dy) >= kTolerance;
  }
  bool reaches(int x, int y) const {  // overlaps the square of pixel (x, y)
    const float fx = static_cast<float>(x), fy = static_cast<float>(y);
    return fx + 0.5f >= min_x && fx - 0.5f <= max_x && fy + 0.5f >= min_y && fy - 0.5f <= max_y;
  }
};

// A capsule in camera coordinates, with what the ray tests need.
struct CameraCapsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), ba = Eigen::Vector3d::Zero();  // end a, b - a
  double baba = 0, r = 0, r2 = 0, inv_r = 0;
  double baoa = 0;   // ba . (origin - a)
  double C = 0;      // the constant of the cylinder's quadratic
  double reach = 0;  // no point of the capsule is further from the camera
  float w_max = 0;   // no point of the capsule has a larger 1 / depth
  float grey = 0;
  cv::Rect box;  // pixel bounding box, clipped to the image
};

struct Hit {
  double t = 0;  // along (x, y, 1): camera depth
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

// First intersection of the ray s (x, y, 1), s > 0, with the capsule (the usual quadratic of
// the infinite cylinder, then the end sphere on the side where that hit leaves the body).
bool intersect(const CameraCapsule& c, const Eigen::Vector3d& d, Hit& hit) {
  const double bard = c.ba.dot(d), rdoa = -d.dot(c.a), dd = d.dot(d);
  const double A = c.baba * dd - bard * bard;
  const double B = c.baba * rdoa - c.baoa * bard;
  const double h = B * B - A * c.C;
  if (h < 0) return false;  // misses the infinite cylinder, hence the capsule
  const auto sphere = [&](const Eigen::Vector3d& centre) {
    const double b2 = -d.dot(centre), c2 = centre.squaredNorm() - c.r2;
    const double hs = b2 * b2 - dd * c2;
    if (hs < 0) return false;
    const double ts = (-b2 - std::sqrt(hs)) / dd;
    if (ts <= 0 || (hit.t > 0 && ts >= hit.t)) return false;
    hit.t = ts;
    hit.normal = (ts * d - centre) / c.r;
    return true;
  };
  hit.t = 0;
  if (A > 1e-12 * c.baba * dd) {
    const double t = (-B - std::sqrt(h)) / A;
    const double y = c.baoa + t * bard;
    if (y > 0 && y < c.baba) {
      if (t <= 0) return false;
      hit.t = t;
      hit.normal = (t * d - c.a - c.ba * (y / c.baba)) / c.r;
      return true;
    }
    return sphere(y <= 0 ? c.a : Eigen::Vector3d(c.a + c.ba));
  }
  // A ray along the axis (or a sphere, a == b): the nearer end sphere.
  const bool first = sphere(c.a);
  const bool second = sphere(c.a + c.ba);
  return first || second;
}

// The closest points of the ray s u (s >= 0, |u| = 1) and the capsule's axis segment a + q ba
// (q in [0, 1]), by the usual clamped alternation; a ray meets the capsule iff distance <= r.
struct Closest {
  double distance = 0, s = 0, q = 0;
};
Closest closest(const CameraCapsule& c, const Eigen::Vector3d& u) {
  const double b = u.dot(c.ba), d1 = u.dot(c.a), e = c.ba.dot(c.a);
  const double det = c.baba - b * b;
  Closest out;
  out.q = det > 1e-12 * c.baba ? std::clamp((b * d1 - e) / det, 0.0, 1.0) : 0.0;
  out.s = std::max(0.0, b * out.q + d1);
  if (c.baba > 0) out.q = std::clamp((out.s * b - e) / c.baba, 0.0, 1.0);
  out.distance = (out.s * u - c.a - out.q * c.ba).norm();
  return out;
}

// Lambert shading normalised to a surface facing straight up.
struct Shading {
  Eigen::Vector3d light_camera = Eigen::Vector3d::UnitZ();
  double ambient = 0.4, norm = 1;

  float gain(double n_dot_l) const {
    return static_cast<float>((ambient + (1 - ambient) * std::max(0.0, n_dot_l)) * norm);
  }
};

// The gains of apply_illumination (image_effects.hpp), in the frame's single precision.
void illumination_gains(const IlluminationGradient& g, cv::Size size, std::vector<float>& column,
                        std::vector<float>& row) {
  const IlluminationGains gains = sim::illumination_gains(g, size.width, size.height);
  column.assign(gains.column.begin(), gains.column.end());
  row.assign(gains.row.begin(), gains.row.end());
}

// ---------------------------------------------------------------------------------------------
// Checks.

bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

void check_options(const RenderOptions& o) {
  if (!(o.texture_dpi > 0) || !std::isfinite(o.texture_dpi))
    throw std::invalid_argument("MeshRenderer: texture_dpi must be a positive number");
  if (!(o.max_cell_mm >= 0.5) || !std::isfinite(o.max_cell_mm))
    throw std::invalid_argument("MeshRenderer: max_cell_mm must be a number >= 0.5");
  if (o.edge_samples_per_axis < 1 || o.edge_samples_per_axis > 16)
    throw std::invalid_argument("MeshRenderer: edge_samples_per_axis must be in 1..16");
  if (!std::isfinite(o.paper_white_grey) || !std::isfinite(o.ink_grey))
    throw std::invalid_argument("MeshRenderer: grey levels must be finite");
  if (o.max_cached_cameras < 1)
    throw std::invalid_argument("MeshRenderer: max_cached_cameras must be >= 1");
}

void check_effects(const FrameEffects& e) {
  if (!finite(e.light_direction_world) || !(e.light_direction_world.norm() > 0))
    throw std::invalid_argument("MeshRenderer: the light direction must be finite and non-zero");
  if (!(e.ambient > 0 && e.ambient <= 1))
    throw std::invalid_argument("MeshRenderer: ambient must be in (0, 1]");
  if (!(e.illumination.ratio >= 1.0) || !std::isfinite(e.illumination.ratio) ||
      !std::isfinite(e.illumination.direction_deg))
    throw std::invalid_argument(
        "MeshRenderer: the illumination ratio must be a finite number >= 1");
  if (!(e.blur_sigma_px >= 0) || e.blur_sigma_px > 50)
    throw std::invalid_argument("MeshRenderer: blur_sigma_px must be in [0, 50]");
  if (!e.motion_blur_px.allFinite() || e.motion_blur_px.norm() > 200)
    throw std::invalid_argument("MeshRenderer: motion_blur_px must be finite and at most 200 px");
  if (!(e.noise_sigma_grey >= 0) || !std::isfinite(e.noise_sigma_grey) ||
      !(e.shot_noise_gain >= 0) || !std::isfinite(e.shot_noise_gain))
    throw std::invalid_argument("MeshRenderer: noise levels must be finite and >= 0");
}

void check_world(const WorldState& world, const markers::SheetSpec& spec) {
  const SheetMesh& m = world.sheet;
  if (std::abs(m.width_mm - spec.width_mm) > 1e-6 || std::abs(m.height_mm - spec.height_mm) > 1e-6)
    throw std::invalid_argument("MeshRenderer: the world's sheet is " + std::to_string(m.width_mm) +
                                " x " + std::to_string(m.height_mm) + " mm but the layout's is " +
                                std::to_string(spec.width_mm) + " x " +
                                std::to_string(spec.height_mm) + " mm");
  if (m.cols < 2 || m.rows < 2 || m.nodes_m.size() != static_cast<std::size_t>(m.cols) * m.rows)
    throw std::invalid_argument(
        "MeshRenderer: the sheet mesh needs cols, rows >= 2 and cols * rows nodes");
  for (const auto& p : m.nodes_m)
    if (!finite(p)) throw std::invalid_argument("MeshRenderer: a sheet node is not finite");
  if (!std::isfinite(world.table_grey))
    throw std::invalid_argument("MeshRenderer: the table grey is not finite");
  for (const auto& hand : world.hands) {
    if (!std::isfinite(hand.grey))
      throw std::invalid_argument("MeshRenderer: a hand's grey is not finite");
    for (const auto& c : hand.parts)
      if (!finite(c.a_m) || !finite(c.b_m) || !(c.radius_m > 0) || !std::isfinite(c.radius_m))
        throw std::invalid_argument("MeshRenderer: a capsule needs finite ends and a radius > 0");
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Per-frame state.

struct MeshRenderer::Scratch {
  cv::Size size;
  cv::Mat frame;  // CV_32FC1, grey before blur and noise (valid inside the buffer box)
  cv::Mat depth;  // CV_32FC1, 1 / depth of what the pixel centre sees (0: the table)
  cv::Mat id;     // CV_32SC1: a triangle slot or kFirstCapsule - capsule, where depth > 0
  cv::Mat flag;   // CV_8UC1, re-sampled edge pixels; all zero between renders
  std::vector<float> column_gain, row_gain, row;
  std::vector<Vertex> vertices;
  std::vector<Triangle> triangles;
  std::vector<std::uint8_t> triangle_state;  // per slot: kDrawn | kFront, compact for neighbours
  std::vector<CameraCapsule> capsules;
  struct EdgePixel {
    int x, y, hint;
  };
  std::vector<EdgePixel> edges;
  std::vector<std::pair<int, int>> sample_order;
  struct OutlinePixel {  // a pixel a capsule covers in part
    int x, y, capsule;
    float w, shade, coverage;
  };
  std::vector<OutlinePixel> outline;       // capsule by capsule, in capsule order
  std::vector<std::size_t> outline_start;  // where each capsule's pixels start, and the end

  void ensure(cv::Size s) {
    if (s == size) return;
    size = s;
    frame.create(s, CV_32FC1);
    depth.create(s, CV_32FC1);
    id.create(s, CV_32SC1);
    flag = cv::Mat::zeros(s, CV_8UC1);
  }
};

namespace {

// What every pass of one frame shares.
struct Frame {
  Frame(const MeshRenderer::Textures& textures, const detail::RayTable& ray_table,
        const RenderOptions& render_options, const geometry::PinholeCamera& pinhole,
        MeshRenderer::Scratch& scratch, RenderStats& render_stats)
      : tex(textures),
        rays(ray_table),
        options(render_options),
        camera(pinhole),
        s(scratch),
        stats(render_stats) {}

  const MeshRenderer::Textures& tex;
  const detail::RayTable& rays;
  const RenderOptions& options;
  const geometry::PinholeCamera& camera;
  MeshRenderer::Scratch& s;
  RenderStats& stats;

  cv::Size size;
  cv::Rect image;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // camera_T_world
  Eigen::Vector3d T = Eigen::Vector3d::Zero();
  Eigen::Vector3d camera_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // world +z in camera coordinates
  Shading shading;
  double max_radius = 0;
  // The angle between rays through neighbouring pixels: nominal, and an upper bound (the
  // distortion's local scale stays within 20 % of the focal length on any sane lens).
  double pixel_angle = 0, pixel_angle_bound = 0;
  float table_grey = 0, ink = 0, ink_per_level = 0;

  // The render mesh: vc x vr vertices, cc x cr cells of du x dv mm.
  int vc = 0, vr = 0, cc = 0, cr = 0;
  double du_mm = 0, dv_mm = 0;

  cv::Rect geometry_box;  // pixels geometry may touch
  cv::Rect buffer;        // where the buffers are valid this frame

  float illumination(int x, int y) const { return s.column_gain[x] * s.row_gain[y]; }
  // What the pixel centre sees; the id buffer is only written where something is, so a depth of
  // 0 (nothing in front of the table) stands for the table.
  int id_at(int x, int y) const {
    return s.depth.ptr<float>(y)[x] > 0 ? s.id.ptr<int>(y)[x] : kTable;
  }
  std::size_t vertex_index(int i, int j) const { return static_cast<std::size_t>(j) * vc + i; }
  void add_box(const cv::Rect& r) {
    const cv::Rect c = r & image;
    if (c.empty()) return;
    geometry_box = geometry_box.empty() ? c : (geometry_box | c);
  }
  bool in_buffer(int x, int y) const {
    return x >= buffer.x && y >= buffer.y && x < buffer.x + buffer.width &&
           y < buffer.y + buffer.height;
  }
  // A hit below the table (z < 0) is hidden by it: the rays look down through the table first.
  bool above_table(const Eigen::Vector3d& d, double t) const {
    return camera_world.z() + t * up.dot(d) >= -1e-9;
  }
  // Neighbouring slots of a triangle across its edges 0-1, 1-2, 2-0 (-1 beyond the border).
  void neighbours(int slot, int out[3]) const {
    const int cell = slot / 2, i = cell % cc, j = cell / cc;
    if (slot % 2 == 0) {                                    // (00, 10, 11)
      out[0] = j > 0 ? 2 * ((j - 1) * cc + i) + 1 : -1;     // 00-10: the cell above
      out[1] = i + 1 < cc ? 2 * (j * cc + i + 1) + 1 : -1;  // 10-11: the cell right
      out[2] = slot + 1;                                    // 11-00: the diagonal
    } else {                                                // (00, 11, 01)
      out[0] = slot - 1;                                    // 00-11: the diagonal
      out[1] = j + 1 < cr ? 2 * ((j + 1) * cc + i) : -1;    // 11-01: the cell below
      out[2] = i > 0 ? 2 * (j * cc + i - 1) : -1;           // 01-00: the cell left
    }
  }
  float texture_grey(const Triangle& tri, float u, float t, float hu, float hv) const {
    const BoxTexture& texture = tri.front ? tex.front : tex.back;
    return ink + ink_per_level * texture.box_mean(u - hu, t - hv, u + hu, t + hv);
  }
};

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

void clear_buffers(Frame& f) {
  const cv::Rect& b = f.buffer;
  for (int y = b.y; y < b.y + b.height; ++y) {
    float* frame = f.s.frame.ptr<float>(y);
    const float row_gain = f.s.row_gain[y] * f.table_grey;
    for (int x = b.x; x < b.x + b.width; ++x)
      frame[x] = row_gain * f.s.column_gain[x];
    std::fill_n(f.s.depth.ptr<float>(y) + b.x, b.width, 0.0f);
  }
}

// The sheet: z-buffered triangles, each pixel the face texture's mean over its footprint.
void draw_triangle(Frame& f, std::size_t slot);

// In paper order (which walks the texture in order; measured faster than blocks of cells).
void draw_sheet(Frame& f) {
  for (std::size_t slot = 0; slot < f.s.triangles.size(); ++slot)
    draw_triangle(f, slot);
}

void draw_triangle(Frame& f, std::size_t slot) {
  {
    const Triangle& tri = f.s.triangles[slot];
    if (!tri.drawn) return;
    const BoxTexture& texture = tri.front ? f.tex.front : f.tex.back;
    for (int y = tri.y0; y <= tri.y1; ++y) {
      // The span of x where all three barycentric coordinates are >= 0.
      const float dy = static_cast<float>(y) - tri.oy;
      float lo = static_cast<float>(tri.x0) - tri.ox, hi = static_cast<float>(tri.x1) - tri.ox;
      for (int c = 0; c < 3; ++c) {
        const PlaneF& l = tri.lambda[c];
        const float rest = l.b * dy + l.c + 1e-5f;
        if (l.a > 0)
          lo = std::max(lo, -rest * tri.inverse_a[c]);
        else if (l.a < 0)
          hi = std::min(hi, -rest * tri.inverse_a[c]);
        else if (rest < 0)
          hi = lo - 1;
      }
      const int xs = static_cast<int>(std::ceil(lo + tri.ox));
      const int xe = static_cast<int>(std::floor(hi + tri.ox));
      if (xs > xe) continue;
      float* frame = f.s.frame.ptr<float>(y);
      float* depth = f.s.depth.ptr<float>(y);
      int* id = f.s.id.ptr<int>(y);
      const float dx = static_cast<float>(xs) - tri.ox;
      float pw = tri.w(dx, dy), pu = tri.u(dx, dy), pt = tri.t(dx, dy), pg = tri.g(dx, dy);
      const float row_gain = f.s.row_gain[y];
      for (int x = xs; x <= xe; ++x, pw += tri.w.a, pu += tri.u.a, pt += tri.t.a, pg += tri.g.a) {
        if (!(pw > depth[x])) continue;
        depth[x] = pw;
        id[x] = static_cast<int>(slot);
        const float inv = 1.0f / pw;
        const float tu = pu * inv, tv = pt * inv;
        const float mean =
            texture.box_mean(tu - tri.half_u, tv - tri.half_v, tu + tri.half_u, tv + tri.half_v);
        frame[x] = (f.ink + f.ink_per_level * mean) * (pg * inv) * row_gain * f.s.column_gain[x];
      }
    }
  }
}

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

// What the ray s (x, y, 1) through a pixel centre sees of a capsule: the share of the pixel the
// capsule covers, a ramp one footprint wide across its silhouette (a ray meets the capsule iff
// it passes the axis segment closer than the radius), and the depth and normal of its hit, or of
// the point it grazes when it passes just outside.
struct CapsuleSample {
  double coverage = 0;
  double z = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};
bool sample_capsule(const CameraCapsule& c, const Eigen::Vector3d& d, double pixel_angle,
                    CapsuleSample& out) {
  const double bard = c.ba.dot(d), rdoa = -d.dot(c.a), dd = d.dot(d);
  const double A = c.baba * dd - bard * bard;
  const double B = c.baba * rdoa - c.baoa * bard;
  const double inv_baba = c.baba > 0 ? 1.0 / c.baba : 0.0;  // 0 for a sphere (a == b)
  double s = 0;                                             // ray parameter of the closest approach
  double d2 = 0;                                            // squared distance there from the axis
  Eigen::Vector3d nearest_axis_point;
  bool beside_body = false;
  double h = 0, inv_A = 0;
  if (A > 1e-12 * c.baba * dd) {
    inv_A = 1.0 / A;
    h = B * B - A * c.C;
    s = -B * inv_A;  // closest approach of the ray's line to the axis' line
    const double y = c.baoa + s * bard;
    if (y > 0 && y < c.baba) {
      beside_body = true;
      d2 = c.r2 - h * inv_A * inv_baba;  // h = A baba (r^2 - D^2), D the lines' distance
      nearest_axis_point = c.a + (y * inv_baba) * c.ba;
    } else {
      nearest_axis_point = y <= 0 ? c.a : Eigen::Vector3d(c.a + c.ba);
    }
  } else {  // along the axis (or a sphere): the nearer end
    nearest_axis_point =
        c.a.squaredNorm() <= (c.a + c.ba).squaredNorm() ? c.a : Eigen::Vector3d(c.a + c.ba);
  }
  const Eigen::Vector3d& centre = nearest_axis_point;
  if (!beside_body) {  // beside an end: its sphere
    const double dc = d.dot(centre);
    s = dc / dd;
    d2 = centre.squaredNorm() - dc * s;
  }
  if (!(s > 0)) return false;
  const double footprint = s * std::sqrt(dd) * pixel_angle;
  // Coverage ramps from 0 to 1 as the distance falls from r + footprint / 2 to r - footprint / 2.
  const double far = c.r + 0.5 * footprint, near = c.r - 0.5 * footprint;
  if (d2 >= far * far) return false;
  out.coverage = near > 0 && d2 <= near * near
                     ? 1.0
                     : std::clamp(0.5 - (std::sqrt(std::max(d2, 0.0)) - c.r) / footprint, 0.0, 1.0);
  if (d2 < c.r2) {  // the ray enters the capsule
    if (beside_body && h >= 0) {
      const double t = (-B - std::sqrt(h)) * inv_A;
      const double y = c.baoa + t * bard;
      if (t > 0 && y > 0 && y < c.baba) {
        out.z = t;
        out.normal = (t * d - c.a - c.ba * (y * inv_baba)) * c.inv_r;
        return true;
      }
    }
    Hit hit;
    if (intersect(c, d, hit)) {
      out.z = hit.t;
      out.normal = hit.normal;
      return true;
    }
  }
  const Eigen::Vector3d grazed = s * d;
  out.z = s;
  out.normal = (grazed - centre).normalized();
  return true;
}

// The capsules, nearest first, through each pixel-centre ray: pixels they cover whole are drawn
// now (z-buffered, before the sheet, which then skips what they hide); pixels on their outlines
// are kept for blend_capsule_outlines.
void draw_capsules(Frame& f) {
  auto& s = f.s;
  s.outline.clear();
  s.outline_start.assign(1, 0);
  for (std::size_t c = 0; c < s.capsules.size(); ++c) {
    const CameraCapsule& k = s.capsules[c];
    if (c > 0) s.outline_start.push_back(s.outline.size());
    // Blocks whose rays all miss the capsule are skipped whole: a ray through a block is within
    // its half-diagonal (in pixel angles) of the ray through the block's centre.
    constexpr int kBlock = 8;
    const double block_miss = k.r + k.reach * (kBlock * 0.71 + 1.0) * f.pixel_angle_bound;
    for (int by = k.box.y; by < k.box.y + k.box.height; by += kBlock)
      for (int bx = k.box.x; bx < k.box.x + k.box.width; bx += kBlock) {
        const int ex = std::min(bx + kBlock, k.box.x + k.box.width);
        const int ey = std::min(by + kBlock, k.box.y + k.box.height);
        Eigen::Vector3d centre(0, 0, 1);
        f.rays.ray(0.5 * (bx + ex - 1), 0.5 * (by + ey - 1), centre.x(), centre.y());
        if (closest(k, centre.normalized()).distance > block_miss) continue;
        for (int y = by; y < ey; ++y) {
          float* frame = s.frame.ptr<float>(y);
          float* depth = s.depth.ptr<float>(y);
          int* id = s.id.ptr<int>(y);
          for (int x = bx; x < ex; ++x) {
            if (depth[x] >= k.w_max) continue;  // hidden by something nearer than all of it
            Eigen::Vector3d d(0, 0, 1);
            f.rays.centre_ray(x, y, d.x(), d.y());
            CapsuleSample sample;
            if (!sample_capsule(k, d, f.pixel_angle, sample) || !f.above_table(d, sample.z))
              continue;
            const float w = static_cast<float>(1.0 / sample.z);
            if (!(w > depth[x])) continue;
            const float shade = k.grey * f.shading.gain(sample.normal.dot(f.shading.light_camera)) *
                                f.illumination(x, y);
            if (sample.coverage < 1) {
              s.outline.push_back(
                  {x, y, static_cast<int>(c), w, shade, static_cast<float>(sample.coverage)});
              continue;
            }
            depth[x] = w;
            id[x] = kFirstCapsule - static_cast<int>(c);
            frame[x] = shade;
          }
        }
      }
  }
}

// The capsules' outlines blended over what the sheet, the table and the other capsules left
// there, farthest capsule first. Pixels re-sampled at the sheet's edges (which saw the capsules
// already) are left alone.
void blend_capsule_outlines(Frame& f) {
  auto& s = f.s;
  s.outline_start.push_back(s.outline.size());
  for (std::size_t c = s.outline_start.size() - 1; c-- > 0;)
    for (std::size_t i = s.outline_start[c]; i < s.outline_start[c + 1]; ++i) {
      const auto& p = s.outline[i];
      if (s.flag.ptr<std::uint8_t>(p.y)[p.x]) continue;
      float& depth = s.depth.ptr<float>(p.y)[p.x];
      if (!(p.w > depth)) continue;
      float& frame = s.frame.ptr<float>(p.y)[p.x];
      frame = p.coverage * p.shade + (1 - p.coverage) * frame;
      if (p.coverage >= 0.5f) {
        depth = p.w;
        s.id.ptr<int>(p.y)[p.x] = kFirstCapsule - p.capsule;
      }
    }
}

// Optics and motion over the scene box; the buffer around it holds the table the kernel reads.
cv::Mat blur(Frame& f, const FrameEffects& effects, const cv::Rect& scene, int radius) {
  const double sigma = effects.blur_sigma_px;
  cv::Mat out;
  if (effects.motion_blur_px.norm() > 1e-3) {
    // The exposure's mean over the motion (centred), each position spread by the optics'
    // Gaussian, or splatted bilinearly without it.
    cv::Mat kernel(2 * radius + 1, 2 * radius + 1, CV_32FC1, cv::Scalar(0));
    const double motion = effects.motion_blur_px.norm();
    const int samples = std::max(2, static_cast<int>(std::ceil(motion * 8)));
    for (int q = 0; q < samples; ++q) {
      const double k = (q + 0.5) / samples - 0.5;
      const double mx = k * effects.motion_blur_px.x() + radius;
      const double my = k * effects.motion_blur_px.y() + radius;
      if (sigma > 0) {
        for (int ky = 0; ky <= 2 * radius; ++ky)
          for (int kx = 0; kx <= 2 * radius; ++kx)
            kernel.at<float>(ky, kx) += static_cast<float>(
                std::exp(-((kx - mx) * (kx - mx) + (ky - my) * (ky - my)) / (2 * sigma * sigma)));
      } else {
        const int ix = static_cast<int>(std::floor(mx)), iy = static_cast<int>(std::floor(my));
        const float fx = static_cast<float>(mx - ix), fy = static_cast<float>(my - iy);
        kernel.at<float>(iy, ix) += (1 - fx) * (1 - fy);
        kernel.at<float>(iy, ix + 1) += fx * (1 - fy);
        kernel.at<float>(iy + 1, ix) += (1 - fx) * fy;
        kernel.at<float>(iy + 1, ix + 1) += fx * fy;
      }
    }
    kernel /= cv::sum(kernel)[0];
    cv::filter2D(f.s.frame(scene), out, CV_32F, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  } else if (sigma > 0) {
    cv::GaussianBlur(f.s.frame(scene), out, cv::Size(2 * radius + 1, 2 * radius + 1), sigma, sigma,
                     cv::BORDER_REPLICATE);
  } else {
    out = f.s.frame(scene);
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

MeshRenderer::MeshRenderer(const markers::SheetLayout& layout, RenderOptions options)
    : options_(options), scratch_(std::make_unique<Scratch>()) {
  check_options(options_);
  auto textures = std::make_shared<Textures>();
  textures->spec = layout.spec();
  const cv::Size size = markers::face_image_size(layout.spec(), options_.texture_dpi);
  if (static_cast<std::int64_t>(size.width) * size.height > BoxTexture::kMaxTexels)
    throw std::invalid_argument(
        "MeshRenderer: the face textures would exceed 16 million texels at " +
        std::to_string(options_.texture_dpi) + " dpi; lower texture_dpi");
  textures->texels_per_mm = options_.texture_dpi / 25.4;
  textures->front =
      BoxTexture(markers::render_face(layout, markers::Face::kFront, options_.texture_dpi));
  textures->back =
      BoxTexture(markers::render_face(layout, markers::Face::kBack, options_.texture_dpi));
  textures_ = std::move(textures);
}

MeshRenderer::MeshRenderer(const MeshRenderer& other)
    : options_(other.options_),
      textures_(other.textures_),
      rays_(other.rays_),
      scratch_(std::make_unique<Scratch>()),
      stats_(other.stats_) {}
MeshRenderer& MeshRenderer::operator=(const MeshRenderer& other) {
  if (this != &other) {
    options_ = other.options_;
    textures_ = other.textures_;
    rays_ = other.rays_;
    scratch_ = std::make_unique<Scratch>();
    stats_ = other.stats_;
  }
  return *this;
}
MeshRenderer::MeshRenderer(MeshRenderer&&) noexcept = default;
MeshRenderer& MeshRenderer::operator=(MeshRenderer&&) noexcept = default;
MeshRenderer::~MeshRenderer() = default;

const markers::SheetSpec& MeshRenderer::sheet() const {
  return textures_->spec;
}

const MeshRenderer::RayTable& MeshRenderer::rays_for(const geometry::PinholeCamera& camera) {
  for (std::size_t i = 0; i < rays_.size(); ++i)
    if (rays_[i]->matches(camera.intrinsics())) {
      std::rotate(rays_.begin() + static_cast<std::ptrdiff_t>(i),
                  rays_.begin() + static_cast<std::ptrdiff_t>(i) + 1, rays_.end());
      return *rays_.back();
    }
  if (static_cast<int>(rays_.size()) >= options_.max_cached_cameras) rays_.erase(rays_.begin());
  rays_.push_back(std::make_shared<const RayTable>(camera));
  return *rays_.back();
}

cv::Mat MeshRenderer::render(const WorldState& world, const geometry::PinholeCamera& camera,
                             const FrameEffects& effects, std::uint32_t seed) {
  return render_impl<std::uint8_t>(world, camera, effects, seed);
}

cv::Mat MeshRenderer::render_f32(const WorldState& world, const geometry::PinholeCamera& camera,
                                 const FrameEffects& effects, std::uint32_t seed) {
  return render_impl<float>(world, camera, effects, seed);
}

template <class Out>
cv::Mat MeshRenderer::render_impl(const WorldState& world, const geometry::PinholeCamera& camera,
                                  const FrameEffects& effects, std::uint32_t seed) {
  check_world(world, textures_->spec);
  check_effects(effects);
  const RayTable& rays = rays_for(camera);
  if (!scratch_) scratch_ = std::make_unique<Scratch>();  // moved from
  Scratch& s = *scratch_;
  const cv::Size size(camera.width_px(), camera.height_px());
  s.ensure(size);
  stats_ = {};

  Frame f(*textures_, rays, options_, camera, s, stats_);
  f.size = size;
  f.image = cv::Rect(0, 0, size.width, size.height);
  f.R = camera.camera_T_world().linear();
  f.T = camera.camera_T_world().translation();
  f.camera_world = camera.position_world();
  f.up = f.R.col(2);
  f.shading.ambient = effects.ambient;
  const Eigen::Vector3d light = effects.light_direction_world.normalized();
  f.shading.light_camera = f.R * light;
  f.shading.norm = 1.0 / (effects.ambient + (1 - effects.ambient) * std::max(0.0, light.z()));
  f.max_radius = camera.max_monotonic_radius();
  f.pixel_angle = 1.0 / std::sqrt(camera.intrinsics().fx * camera.intrinsics().fy);
  f.pixel_angle_bound = 1.2 / std::min(camera.intrinsics().fx, camera.intrinsics().fy);
  f.table_grey = static_cast<float>(world.table_grey);
  f.ink = static_cast<float>(options_.ink_grey);
  f.ink_per_level = static_cast<float>((options_.paper_white_grey - options_.ink_grey) / 255.0);
  illumination_gains(effects.illumination, size, s.column_gain, s.row_gain);

  build_vertices(f, world.sheet);
  setup_triangles(f);
  setup_capsules(f, world);

  // The scene box is rendered and blurred; the buffer box around it adds the blur's support
  // (table). Outside the scene box the frame is the table.
  const double sigma = effects.blur_sigma_px;
  const double motion = effects.motion_blur_px.norm();
  int blur_radius = 0;
  if (motion > 1e-3)
    blur_radius = static_cast<int>(std::ceil(4 * sigma + motion / 2)) + 1;
  else if (sigma > 0)
    blur_radius = ((cvRound(sigma * 8 + 1) | 1) - 1) / 2;  // OpenCV's own size for CV_32F
  const auto grown = [&](const cv::Rect& r, int by) {
    return cv::Rect(r.x - by, r.y - by, r.width + 2 * by, r.height + 2 * by) & f.image;
  };
  const cv::Rect scene =
      f.geometry_box.empty() ? cv::Rect() : grown(f.geometry_box, 1 + blur_radius);
  f.buffer = scene.empty() ? cv::Rect() : grown(scene, blur_radius);
  stats_.scene_box = scene;

  cv::Mat blurred;
  if (!scene.empty()) {
    clear_buffers(f);
    draw_capsules(f);
    draw_sheet(f);
    collect_edges(f);
    resample_edges(f);
    blend_capsule_outlines(f);
    for (const auto& e : s.edges)
      s.flag.ptr<std::uint8_t>(e.y)[e.x] = 0;
    blurred = blur(f, effects, scene, blur_radius);
  }

  // The sensor: noise on every pixel, then rounding (for 8-bit output).
  cv::Mat out(size, cv::DataType<Out>::type);
  const std::uint32_t key = detail::noise_key(seed);
  const float read2 = static_cast<float>(effects.noise_sigma_grey * effects.noise_sigma_grey);
  const float shot = static_cast<float>(effects.shot_noise_gain);
  s.row.resize(size.width);
  for (int y = 0; y < size.height; ++y) {
    const float row_gain = s.row_gain[y] * f.table_grey;
    for (int x = 0; x < size.width; ++x)
      s.row[x] = row_gain * s.column_gain[x];
    if (!scene.empty() && y >= scene.y && y < scene.y + scene.height) {
      const float* src = blurred.ptr<float>(y - scene.y);
      std::copy(src, src + scene.width, s.row.begin() + scene.x);
    }
    detail::add_noise_row(s.row.data(), size.width, key,
                          static_cast<std::uint32_t>(y) * static_cast<std::uint32_t>(size.width),
                          read2, shot, out.ptr<Out>(y));
  }
  return out;
}

}  // namespace papertrack::sim
