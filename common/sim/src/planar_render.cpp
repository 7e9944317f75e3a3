#include "papertrack/sim/planar_render.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

#include "papertrack/sim/coverage_raster.hpp"
#include "papertrack/sim/image_effects.hpp"

namespace papertrack::sim {
namespace {

struct FaceColours {
  double paper, ink;
};
FaceColours colours(Face face, const PlanarRenderOptions& o) {
  return face == Face::kFront ? FaceColours{o.paper_white_grey, o.ink_grey}
                              : FaceColours{o.ink_grey, o.paper_white_grey};
}

void check(const PlanarRenderOptions& o) {
  if (o.image_size.width <= 0 || o.image_size.height <= 0)
    throw std::invalid_argument("planar render: image size must be positive");
}

// The sign convention of planar_view.hpp: positive depth in front of the camera.
cv::Matx33d with_positive_depth(const cv::Matx33d& H, double width_mm, double height_mm) {
  for (const Point2 c :
       {Point2{0, 0}, Point2{width_mm, 0}, Point2{width_mm, height_mm}, Point2{0, height_mm}})
    if (depth(H, c) >= 0) return H;
  return -1.0 * H;
}

// Clips a convex polygon in homogeneous image coordinates to the image (plus a margin) and to
// positive depth, so that no vertex behind the camera or at infinity reaches the raster.
class FrustumClipper {
 public:
  explicit FrustumClipper(cv::Size size) {
    const double x0 = -1.5, y0 = -1.5, x1 = size.width + 0.5, y1 = size.height + 0.5;
    planes_ = {cv::Vec3d(1, 0, -x0), cv::Vec3d(-1, 0, x1), cv::Vec3d(0, 1, -y0),
               cv::Vec3d(0, -1, y1), cv::Vec3d(0, 0, 1)};
  }

  // Returns the number of clipped vertices written to `out`.
  template <std::size_t N>
  std::size_t clip(const std::array<cv::Vec3d, 4>& in, std::array<Point2, N>& out) const {
    std::array<cv::Vec3d, N> a{}, b{};
    std::size_t count = in.size();
    std::copy(in.begin(), in.end(), a.begin());
    for (std::size_t p = 0; p < planes_.size(); ++p) {
      const cv::Vec3d& plane = planes_[p];
      const double bias = p == 4 ? 1e-9 : 0.0;  // depth strictly positive
      std::size_t kept = 0;
      for (std::size_t i = 0; i < count && kept + 2 <= N; ++i) {
        const cv::Vec3d& s = a[i];
        const cv::Vec3d& e = a[(i + 1) % count];
        const double ds = plane.dot(s) - bias, de = plane.dot(e) - bias;
        if (ds >= 0) b[kept++] = s;
        if ((ds >= 0) != (de >= 0)) b[kept++] = s + (ds / (ds - de)) * (e - s);
      }
      count = kept;
      if (count < 3) return 0;
      std::swap(a, b);
    }
    for (std::size_t i = 0; i < count; ++i)
      out[i] = {a[i][0] / a[i][2], a[i][1] / a[i][2]};
    return count;
  }

 private:
  std::array<cv::Vec3d, 5> planes_;
};

void add_rect(CoverageRaster& raster, const FrustumClipper& clipper, const cv::Matx33d& H,
              const Rect2& r, double weight) {
  const std::array<cv::Vec3d, 4> corners = {
      H * cv::Vec3d(r.x0, r.y0, 1), H * cv::Vec3d(r.x1, r.y0, 1), H * cv::Vec3d(r.x1, r.y1, 1),
      H * cv::Vec3d(r.x0, r.y1, 1)};
  std::array<Point2, 16> clipped;
  const std::size_t n = clipper.clip(corners, clipped);
  if (n >= 3) raster.add_polygon(std::span<const Point2>(clipped.data(), n), weight);
}

}  // namespace

PaperPattern pattern_of(const markers::SheetLayout& layout) {
  using markers::kBarCount;
  PaperPattern pattern{layout.spec().width_mm, layout.spec().height_mm, {}};
  const double unit = layout.unit_mm();
  for (const auto& m : layout.markers()) {
    const auto paper_rect = [&](Rect2 local) {
      const Point2 a = m.to_paper_mm({local.x0, local.y0}), b = m.to_paper_mm({local.x1, local.y1});
      return Rect2{a.x, a.y, b.x, b.y};
    };
    pattern.rects.push_back(
        {paper_rect({0, 0, markers::kMarkerWidthUnits, markers::kMarkerHeightUnits}), +1});
    for (int bar = 0; bar < kBarCount; ++bar)
      pattern.rects.push_back({paper_rect(markers::bar_rect_units(bar)), -1});
    const double half = markers::kDotSizeUnits * unit / 2;
    for (const auto& d : m.dots)
      pattern.rects.push_back(
          {{d.center_mm.x - half, d.center_mm.y - half, d.center_mm.x + half, d.center_mm.y + half},
           +1});
  }
  return pattern;
}

cv::Mat render_planar_f32(const PaperPattern& pattern, Face face, const cv::Matx33d& image_H_paper,
                          const PlanarRenderOptions& options) {
  check(options);
  const cv::Matx33d H = with_positive_depth(image_H_paper, pattern.width_mm, pattern.height_mm);
  const FaceColours c = colours(face, options);
  // Grey = table + (paper - table) coverage(paper) + (ink - paper) coverage(ink): linear in the
  // shapes, so one raster takes them all with these weights.
  CoverageRaster raster(options.image_size);
  const FrustumClipper clipper(options.image_size);
  add_rect(raster, clipper, H, {0, 0, pattern.width_mm, pattern.height_mm},
           c.paper - options.table_grey);
  for (const InkRect& r : pattern.rects)
    add_rect(raster, clipper, H, r.rect_mm, r.ink * (c.ink - c.paper));
  return raster.take_resolved(static_cast<float>(options.table_grey));
}

cv::Mat render_planar(const markers::SheetLayout& layout, Face face,
                      const cv::Matx33d& image_H_paper, const PlanarRenderOptions& options) {
  return to_grey8(render_planar_f32(pattern_of(layout), face, image_H_paper, options));
}

cv::Mat render_planar_supersampled(const markers::SheetLayout& layout, Face face,
                                   const cv::Matx33d& image_H_paper,
                                   const PlanarRenderOptions& options,
                                   const SupersampleOptions& sampling) {
  check(options);
  const auto& spec = layout.spec();
  const cv::Matx33d H = with_positive_depth(image_H_paper, spec.width_mm, spec.height_mm);
  // With the exact inverse, the third coordinate of paper_H_image (u, v, 1) is 1 / depth.
  const cv::Matx33d G = H.inv();
  const float table = static_cast<float>(options.table_grey);
  const float dark = static_cast<float>(options.ink_grey);  // is_dark already inverts the back
  const float light = static_cast<float>(options.paper_white_grey);
  const auto shade = [&](Point2 u) {
    const double x = G(0, 0) * u.x + G(0, 1) * u.y + G(0, 2);
    const double y = G(1, 0) * u.x + G(1, 1) * u.y + G(1, 2);
    const double w = G(2, 0) * u.x + G(2, 1) * u.y + G(2, 2);
    if (!(w > 0)) return table;
    const Point2 p{x / w, y / w};
    if (p.x < 0 || p.y < 0 || p.x >= spec.width_mm || p.y >= spec.height_mm) return table;
    return layout.is_dark(face, p) ? dark : light;
  };
  return render_supersampled(options.image_size, shade, sampling);
}

}  // namespace papertrack::sim
