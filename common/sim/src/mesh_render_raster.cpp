#include <algorithm>
#include <cmath>

#include "mesh_render_internal.hpp"

namespace papertrack::sim::detail {

namespace {

// The sheet: z-buffered triangles, each pixel the face texture's mean over its footprint.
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

}  // namespace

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
// In paper order (which walks the texture in order; measured faster than blocks of cells).
void draw_sheet(Frame& f) {
  for (std::size_t slot = 0; slot < f.s.triangles.size(); ++slot)
    draw_triangle(f, slot);
}

}  // namespace papertrack::sim::detail
