#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "mesh_render_internal.hpp"

namespace papertrack::sim::detail {

namespace {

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

}  // namespace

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

}  // namespace papertrack::sim::detail
