#pragma once
// The mesh renderer's internals, shared by its stages (mesh_render.cpp runs them in order):
// the per-frame state, the render mesh's vertices and triangles, the capsules in camera
// coordinates, and the stage functions. Small helpers the stages call in their inner loops are
// inline here.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "box_texture.hpp"
#include "papertrack/sim/mesh_render.hpp"
#include "ray_table.hpp"

namespace papertrack::sim::detail {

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
inline double length2d(double x, double y) {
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
inline bool intersect(const CameraCapsule& c, const Eigen::Vector3d& d, Hit& hit) {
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
inline Closest closest(const CameraCapsule& c, const Eigen::Vector3d& u) {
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

}  // namespace papertrack::sim::detail

namespace papertrack::sim {

struct MeshRenderer::Textures {
  markers::SheetSpec spec;
  double texels_per_mm = 0;
  detail::BoxTexture front;  // front.png: texel x = paper x * texels_per_mm
  // back.png, as printed (mirrored): texel x = (W - paper x) * texels_per_mm
  detail::BoxTexture back;
};

struct MeshRenderer::RayTable : detail::RayTable {
  using detail::RayTable::RayTable;
};

struct MeshRenderer::Scratch {
  cv::Size size;
  cv::Mat frame;  // CV_32FC1, grey before blur and noise (valid inside the buffer box)
  cv::Mat depth;  // CV_32FC1, 1 / depth of what the pixel centre sees (0: the table)
  cv::Mat id;     // CV_32SC1: a triangle slot or kFirstCapsule - capsule, where depth > 0
  cv::Mat flag;   // CV_8UC1, re-sampled edge pixels; all zero between renders
  // CV_32FC1, the blurred scene box (a view of it each frame: the box's size changes, the
  // buffer does not, so a frame allocates no image).
  cv::Mat blurred;
  // CV_32FC1, render_exposure's sum and each sub-frame. Allocated with the others, never on a
  // frame: pages untouched (no exposure of several sub-frames yet) take no resident memory.
  cv::Mat exposure_sum, sub_frame;
  std::vector<float> column_gain, row_gain, row;
  std::vector<detail::Vertex> vertices;
  std::vector<detail::Triangle> triangles;
  std::vector<std::uint8_t> triangle_state;  // per slot: kDrawn | kFront, compact for neighbours
  std::vector<detail::CameraCapsule> capsules;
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
    blurred.create(s, CV_32FC1);
    exposure_sum.create(s, CV_32FC1);
    sub_frame.create(s, CV_32FC1);
  }
};

}  // namespace papertrack::sim

namespace papertrack::sim::detail {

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

// Input checks (mesh_render_checks.cpp): each throws std::invalid_argument with what is wrong.
void check_options(const RenderOptions& o);
void check_effects(const FrameEffects& e);
void check_world(const WorldState& world, const markers::SheetSpec& spec);

// The frame's set-up (mesh_render_setup.cpp).
// Projects the render mesh's vertices (the world's cells subdivided) and shades them.
void build_vertices(Frame& f, const SheetMesh& mesh);
// Sets up each cell's two triangles for rasterising: planes, face, pixel extent.
void setup_triangles(Frame& f);
// Puts the hands' capsules in camera coordinates with their pixel boxes, nearest first.
void setup_capsules(Frame& f, const WorldState& world);

// Rasterising the sheet (mesh_render_raster.cpp).
// Fills the buffer box with the lit table and clears its depth.
void clear_buffers(Frame& f);
// Draws the sheet's triangles z-buffered, each pixel the texture's mean over its footprint.
void draw_sheet(Frame& f);

// Edge anti-aliasing (mesh_render_edges.cpp).
// Marks the pixels the sheet's outline and silhouettes cross.
void collect_edges(Frame& f);
// Re-samples each edge pixel as the mean of sub-pixel samples of sheet, capsules and table.
void resample_edges(Frame& f);

// Hands (mesh_render_hands.cpp).
// Draws the pixels the capsules cover whole and keeps those on their outlines.
void draw_capsules(Frame& f);
// Blends the capsules' outline pixels over what lies behind them, farthest first.
void blend_capsule_outlines(Frame& f);

// Effects (mesh_render_effects.cpp).
// The illumination gradient's column and row gains, in float.
void illumination_gains(const IlluminationGradient& g, cv::Size size, std::vector<float>& column,
                        std::vector<float>& row);
// The scene box blurred by the optics and the motion.
cv::Mat blur(Frame& f, const FrameEffects& effects, const cv::Rect& scene, int radius);

}  // namespace papertrack::sim::detail
