#include "papertrack/sim/coverage_raster.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace papertrack::sim {

CoverageRaster::CoverageRaster(cv::Size size) : size_(size) {
  if (size.width <= 0 || size.height <= 0)
    throw std::invalid_argument("CoverageRaster: image size must be positive");
}

void CoverageRaster::clear() { cells_.release(); }

float* CoverageRaster::row_cells(int row) {
  if (cells_.empty()) cells_ = cv::Mat::zeros(size_, CV_32FC1);
  return cells_.ptr<float>(row);
}

void CoverageRaster::add_polygon(std::span<const Point2> v, double weight) {
  if (v.size() < 3 || weight == 0.0) return;
  double twice_area = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Point2& a = v[i];
    const Point2& b = v[(i + 1) % v.size()];
    twice_area += a.x * b.y - b.x * a.y;
  }
  if (twice_area == 0.0) return;
  // With y down, a positive shoelace sum means the left edges run upwards; those must raise
  // the coverage, so the orientation decides the sign of every edge's deposit.
  const double signed_weight = twice_area > 0 ? weight : -weight;
  for (std::size_t i = 0; i < v.size(); ++i)
    add_edge(v[i], v[(i + 1) % v.size()], signed_weight);
}

void CoverageRaster::add_edge(Point2 a, Point2 b, double weight) {
  // Cell coordinates: pixel (x, y) covers [x, x + 1) x [y, y + 1).
  a.x += 0.5, a.y += 0.5, b.x += 0.5, b.y += 0.5;
  if (a.y == b.y) return;
  // An upward edge raises coverage to its right, a downward one lowers it; walk top to bottom.
  double sign = -weight;
  if (a.y > b.y) std::swap(a, b), sign = weight;
  const double y0 = std::max(a.y, 0.0), y1 = std::min(b.y, static_cast<double>(size_.height));
  if (!(y0 < y1)) return;
  const double dx_dy = (b.x - a.x) / (b.y - a.y);
  const int row_end = std::min(size_.height, static_cast<int>(std::ceil(y1)));
  for (int row = static_cast<int>(std::floor(y0)); row < row_end; ++row) {
    const double ya = std::max(y0, static_cast<double>(row));
    const double yb = std::min(y1, row + 1.0);
    if (!(ya < yb)) continue;
    add_row_piece(row, a.x + (ya - a.y) * dx_dy, a.x + (yb - a.y) * dx_dy, sign * (yb - ya));
  }
}

void CoverageRaster::add_row_piece(int row, double xa, double xb, double height) {
  // The coverage of a row depends only on the edge pieces inside it; pieces left of the image
  // cover all of it (they act as a vertical edge at x = 0), pieces right of it cover nothing.
  if (xa > xb) std::swap(xa, xb);
  const double width = size_.width;
  float* cells = row_cells(row);
  if (xb <= 0.0) {
    cells[0] += static_cast<float>(height);
    return;
  }
  if (xa >= width) return;
  if (xa < 0.0) {
    const double left = height * (-xa / (xb - xa));
    cells[0] += static_cast<float>(left);
    height -= left;
    xa = 0.0;
  }
  if (xb > width) {
    height -= height * ((xb - width) / (xb - xa));
    xb = width;
  }
  add_clipped_piece(row, xa, xb, height);
}

void CoverageRaster::add_clipped_piece(int row, double xa, double xb, double height) {
  float* cells = row_cells(row);
  const int last = size_.width - 1;
  const int i0 = std::min(static_cast<int>(xa), last);
  const int i1 = std::min(static_cast<int>(xb), last);
  // A piece of height h whose mean x sits at fraction f of cell i covers h (1 - f) of cell i and
  // all of every cell further right: deposit h (1 - f) in i and h f in i + 1.
  const auto deposit = [cells, last](int i, double h, double f) {
    cells[i] += static_cast<float>(h * (1.0 - f));
    if (i < last) cells[i + 1] += static_cast<float>(h * f);
  };
  if (i0 == i1) {
    deposit(i0, height, 0.5 * (xa + xb) - i0);
    return;
  }
  const double h_per_x = height / (xb - xa);
  double used = (i0 + 1 - xa) * h_per_x;
  deposit(i0, used, 0.5 * (xa + i0 + 1) - i0);
  for (int i = i0 + 1; i < i1; ++i) {
    deposit(i, h_per_x, 0.5);
    used += h_per_x;
  }
  deposit(i1, height - used, 0.5 * (i1 + xb) - i1);
}

namespace {
// Running sum of each row of `cells` (zeros when empty), mapped through `finish`; `out` may be
// `cells` itself (each cell is read before it is overwritten).
template <class Finish>
void integrate_rows(const cv::Mat& cells, cv::Mat& out, cv::Size size, Finish&& finish) {
  const bool any = !cells.empty();  // before create(): `out` may be `cells`
  out.create(size, CV_32FC1);
  for (int y = 0; y < size.height; ++y) {
    const float* row = any ? cells.ptr<float>(y) : nullptr;
    float* dst = out.ptr<float>(y);
    double sum = 0;
    for (int x = 0; x < size.width; ++x) {
      if (row) sum += row[x];
      dst[x] = finish(sum);
    }
  }
}
}  // namespace

void CoverageRaster::resolve(cv::Mat& out, float base) const {
  integrate_rows(cells_, out, size_, [base](double sum) { return base + static_cast<float>(sum); });
}

void CoverageRaster::resolve_union(cv::Mat& out) const {
  integrate_rows(cells_, out, size_,
                 [](double sum) { return static_cast<float>(std::clamp(sum, 0.0, 1.0)); });
}

cv::Mat CoverageRaster::take_resolved(float base) {
  cv::Mat out = cells_.empty() ? cv::Mat(cv::Mat::zeros(size_, CV_32FC1)) : cells_;
  cells_ = cv::Mat();
  integrate_rows(out, out, size_, [base](double sum) { return base + static_cast<float>(sum); });
  return out;
}

}  // namespace papertrack::sim
