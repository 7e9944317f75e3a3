#include "papertrack/markers/sheet_render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace papertrack::markers {
namespace {

constexpr double kMmPerInch = 25.4;
// Rows accumulated at a time: the float buffer stays small even for the largest images.
constexpr int kBandRows = 64;

std::string whole_number(double value) {
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), "%.7g", value);
  return buf.data();
}

int side_px(double length_mm, double dpi, const char* what) {
  const double px = std::round(length_mm / kMmPerInch * dpi);
  if (!(px >= 1.0 && px <= kMaxImageSidePx))
    throw std::invalid_argument(std::string("sheet image ") + what + " of " + whole_number(px) +
                                " px is outside 1.." + std::to_string(kMaxImageSidePx) +
                                " (paper size or dpi too large)");
  return static_cast<int>(px);
}

// Overlap lengths of [a, b) (in pixel units) with the pixels [i, i+1) of 0..count-1.
struct Coverage1D {
  int first = 0;
  std::vector<float> weight;  // weight[k] belongs to pixel first + k
};

Coverage1D coverage_1d(double a, double b, int count) {
  Coverage1D c;
  const double lo = std::max(a, 0.0), hi = std::min(b, static_cast<double>(count));
  if (!(hi > lo)) return c;
  c.first = static_cast<int>(std::floor(lo));
  const int last = std::min(count - 1, static_cast<int>(std::ceil(hi)) - 1);
  for (int i = c.first; i <= last; ++i) {
    const double w = std::min(hi, i + 1.0) - std::max(lo, static_cast<double>(i));
    c.weight.push_back(static_cast<float>(std::max(w, 0.0)));
  }
  return c;
}

}  // namespace

cv::Size face_image_size(const SheetSpec& spec, double dpi) {
  if (!(dpi > 0) || !std::isfinite(dpi))
    throw std::invalid_argument("dpi must be a positive number, got " + std::to_string(dpi));
  return {side_px(spec.width_mm, dpi, "width"), side_px(spec.height_mm, dpi, "height")};
}

Point2 pixel_from_paper_mm(const SheetSpec& spec, Face face, double dpi, Point2 paper_mm) {
  const Point2 view = view_from_paper_mm(spec, face, paper_mm);
  const double px_per_mm = dpi / kMmPerInch;
  return {view.x * px_per_mm - 0.5, view.y * px_per_mm - 0.5};
}

Point2 paper_mm_from_pixel(const SheetSpec& spec, Face face, double dpi, Point2 pixel) {
  const double mm_per_px = kMmPerInch / dpi;
  return paper_from_view_mm(spec, face, {(pixel.x + 0.5) * mm_per_px, (pixel.y + 0.5) * mm_per_px});
}

cv::Mat render_artwork(const FaceArtwork& art, double dpi) {
  const SheetSpec spec{art.width_mm, art.height_mm, 1, 1};
  const cv::Size size = face_image_size(spec, dpi);
  const double px_per_mm = dpi / kMmPerInch;

  // Coverage of each rectangle along x and y; with the nesting of FaceArtwork the darkness of a
  // pixel is background + sum(sign * x overlap * y overlap), exact up to float rounding.
  struct Prepared {
    Coverage1D x, y;
    float sign;
  };
  std::vector<Prepared> rects;
  rects.reserve(art.rects.size());
  for (const ArtworkRect& r : art.rects) {
    Prepared p{coverage_1d(r.rect_mm.x0 * px_per_mm, r.rect_mm.x1 * px_per_mm, size.width),
               coverage_1d(r.rect_mm.y0 * px_per_mm, r.rect_mm.y1 * px_per_mm, size.height),
               r.dark ? 1.0f : -1.0f};
    if (!p.x.weight.empty() && !p.y.weight.empty()) rects.push_back(std::move(p));
  }

  cv::Mat image(size, CV_8UC1);
  const float background = art.background_dark ? 1.0f : 0.0f;
  std::vector<float> dark(static_cast<std::size_t>(size.width) * kBandRows);
  for (int band0 = 0; band0 < size.height; band0 += kBandRows) {
    const int band1 = std::min(size.height, band0 + kBandRows);
    std::fill(dark.begin(), dark.end(), background);
    for (const Prepared& p : rects) {
      const int y_end = p.y.first + static_cast<int>(p.y.weight.size());
      const int v0 = std::max(band0, p.y.first), v1 = std::min(band1, y_end);
      for (int v = v0; v < v1; ++v) {
        const float wy = p.sign * p.y.weight[v - p.y.first];
        float* row = dark.data() + static_cast<std::size_t>(v - band0) * size.width + p.x.first;
        const float* wx = p.x.weight.data();
        const std::size_t n = p.x.weight.size();
        for (std::size_t k = 0; k < n; ++k)
          row[k] += wy * wx[k];
      }
    }
    for (int v = band0; v < band1; ++v) {
      const float* d = dark.data() + static_cast<std::size_t>(v - band0) * size.width;
      auto* out = image.ptr<unsigned char>(v);
      for (int u = 0; u < size.width; ++u) {
        const float level = 255.0f * (1.0f - std::clamp(d[u], 0.0f, 1.0f));
        out[u] = static_cast<unsigned char>(level + 0.5f);
      }
    }
  }
  return image;
}

cv::Mat render_face(const SheetLayout& layout, Face face, double dpi) {
  return render_artwork(face_artwork(layout, face), dpi);
}

}  // namespace papertrack::markers
