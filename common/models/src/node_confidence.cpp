#include "papertrack/models/node_confidence.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace papertrack::models {
namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

// Convex hull (counter-clockwise, Andrew's monotone chain) of paper points.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0)
      --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0)
      --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// Inside or on a counter-clockwise convex polygon of at least three points (slack in mm).
bool inside(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& q) {
  if (hull.size() < 3) return false;
  constexpr double kSlackMm2 = 1e-6;
  for (std::size_t i = 0; i < hull.size(); ++i)
    if (cross(hull[i], hull[(i + 1) % hull.size()], q) < -kSlackMm2) return false;
  return true;
}

}  // namespace

std::string_view to_string(NodeSupport support) {
  switch (support) {
    case NodeSupport::kData:
      return "data";
    case NodeSupport::kInterpolated:
      return "interpolated";
    case NodeSupport::kExtrapolated:
      return "extrapolated";
  }
  return "?";
}

std::vector<NodeConfidence> node_confidence(const PaperState& state,
                                            const markers::SheetLayout& layout,
                                            const NodeConfidenceOptions& o) {
  std::vector<Eigen::Vector2d> seen, unseen;
  for (const MarkerState& m : state.markers) {
    if (const markers::PlacedMarker* p = layout.find(m.id))
      (m.seen ? seen : unseen).emplace_back(p->center_mm.x, p->center_mm.y);
  }
  const std::vector<Eigen::Vector2d> hull = convex_hull(seen);
  std::vector<NodeConfidence> out(state.surface.paper_mm.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Eigen::Vector2d q = state.surface.paper_mm[i];
    double d2 = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& s : seen)
      d2 = std::min(d2, (q - s).squaredNorm());
    // A node in the cell of a marker that was not seen (nearer to its centre than to any seen
    // one's) is not supported by data, however near a seen one: that marker may be folded or
    // turned away (the folded corners of the random scenes).
    double unseen2 = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& u : unseen)
      unseen2 = std::min(unseen2, (q - u).squaredNorm());
    NodeConfidence& c = out[i];
    c.data_distance_mm = std::sqrt(d2);
    const double bend_mm = d2 / (2.0 * o.bend_radius_mm);
    if (c.data_distance_mm <= o.data_radius_mm && d2 <= unseen2) {
      c.support = NodeSupport::kData;
      c.uncertainty_mm = o.data_floor_mm + o.data_scale * bend_mm;
    } else if (inside(hull, q)) {
      c.support = NodeSupport::kInterpolated;
      c.uncertainty_mm = o.interpolated_floor_mm + o.interpolated_scale * bend_mm;
    } else {
      c.support = NodeSupport::kExtrapolated;
      c.uncertainty_mm = o.extrapolated_floor_mm + o.extrapolated_scale * bend_mm;
    }
  }
  return out;
}

}  // namespace papertrack::models
