#include "papertrack/evaluation/model_error.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace papertrack::evaluation {
namespace {

struct Rms {
  double sum_sq = 0.0, max = 0.0;
  int n = 0;
  void add(double v) {
    sum_sq += v * v;
    max = std::max(max, std::abs(v));
    ++n;
  }
  double rms() const { return n ? std::sqrt(sum_sq / n) : 0.0; }
};

}  // namespace

std::vector<double> node_errors_mm(const models::PaperState& state, const sim::SheetMesh& truth) {
  const auto& grid = state.surface;
  std::vector<double> errors;
  errors.reserve(grid.nodes_m.size());
  for (std::size_t i = 0; i < grid.nodes_m.size(); ++i) {
    const Eigen::Vector3d t = truth.point_m(grid.paper_mm[i].x(), grid.paper_mm[i].y());
    errors.push_back((grid.nodes_m[i] - t).norm() * 1e3);
  }
  return errors;
}

ModelError model_error(const models::PaperState& state, const sim::SheetMesh& truth,
                       const markers::SheetLayout& layout) {
  const auto& grid = state.surface;
  if (grid.cols < 2 || grid.rows < 2 || grid.nodes_m.size() != grid.paper_mm.size() ||
      grid.nodes_m.size() != static_cast<std::size_t>(grid.cols * grid.rows))
    throw std::invalid_argument("model_error: the state has no surface grid");
  if (std::abs(truth.width_mm - layout.spec().width_mm) > 1e-6 ||
      std::abs(truth.height_mm - layout.spec().height_mm) > 1e-6)
    throw std::invalid_argument("model_error: the true sheet's size differs from the layout's");

  ModelError e;
  Rms surface;
  for (double d : node_errors_mm(state, truth))
    surface.add(d);
  e.surface_rms_mm = surface.rms();
  e.surface_max_mm = surface.max;

  Rms all, seen, hidden, normal;
  for (const auto& m : state.markers) {
    const auto* placed = layout.find(m.id);
    if (!placed) continue;
    const double x = placed->center_mm.x, y = placed->center_mm.y;
    const double d = (m.world_T_marker.translation() - truth.point_m(x, y)).norm() * 1e3;
    all.add(d);
    (m.seen ? seen : hidden).add(d);
    // The marker frame's z is paper z: out of the back face, minus the front normal.
    const Eigen::Vector3d true_z = -truth.front_normal(x, y);
    const double cos_angle = std::clamp(m.world_T_marker.linear().col(2).dot(true_z), -1.0, 1.0);
    normal.add(std::acos(cos_angle) * 180.0 / std::numbers::pi);
  }
  e.center_rms_mm = all.rms();
  e.center_max_mm = all.max;
  e.seen_center_rms_mm = seen.rms();
  e.hidden_center_rms_mm = hidden.rms();
  e.seen_markers = seen.n;
  e.hidden_markers = hidden.n;
  e.marker_normal_rms_deg = normal.rms();

  Rms edges;
  const auto node = [&](int c, int r) { return static_cast<std::size_t>(r * grid.cols + c); };
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      for (const auto& [dc, dr] : {std::pair{1, 0}, std::pair{0, 1}}) {
        if (c + dc >= grid.cols || r + dr >= grid.rows) continue;
        const auto a = node(c, r), b = node(c + dc, r + dr);
        const double paper_m = (grid.paper_mm[a] - grid.paper_mm[b]).norm() * 1e-3;
        const double world_m = (grid.nodes_m[a] - grid.nodes_m[b]).norm();
        edges.add(100.0 * (world_m - paper_m) / paper_m);
      }
    }
  }
  e.edge_rms_percent = edges.rms();
  e.edge_max_percent = edges.max;
  return e;
}

void ErrorAccumulator::add(const ModelError& e) {
  const auto sq = [](double& sum, double v) { sum += v * v; };
  const auto mx = [](double& m, double v) { m = std::max(m, v); };
  sq(sum_sq_.surface_rms_mm, e.surface_rms_mm);
  mx(sum_sq_.surface_max_mm, e.surface_max_mm);
  sq(sum_sq_.center_rms_mm, e.center_rms_mm);
  mx(sum_sq_.center_max_mm, e.center_max_mm);
  sq(sum_sq_.seen_center_rms_mm, e.seen_center_rms_mm);
  sq(sum_sq_.hidden_center_rms_mm, e.hidden_center_rms_mm);
  sum_sq_.seen_markers += e.seen_markers;
  sum_sq_.hidden_markers += e.hidden_markers;
  sq(sum_sq_.marker_normal_rms_deg, e.marker_normal_rms_deg);
  sq(sum_sq_.edge_rms_percent, e.edge_rms_percent);
  mx(sum_sq_.edge_max_percent, e.edge_max_percent);
  ++frames;
}

ModelError ErrorAccumulator::summary() const {
  if (frames == 0) return {};
  const auto rms = [&](double sum) { return std::sqrt(sum / frames); };
  ModelError s = sum_sq_;
  s.surface_rms_mm = rms(sum_sq_.surface_rms_mm);
  s.center_rms_mm = rms(sum_sq_.center_rms_mm);
  s.seen_center_rms_mm = rms(sum_sq_.seen_center_rms_mm);
  s.hidden_center_rms_mm = rms(sum_sq_.hidden_center_rms_mm);
  s.marker_normal_rms_deg = rms(sum_sq_.marker_normal_rms_deg);
  s.edge_rms_percent = rms(sum_sq_.edge_rms_percent);
  s.seen_markers = sum_sq_.seen_markers / frames;  // mean per frame
  s.hidden_markers = sum_sq_.hidden_markers / frames;
  return s;
}

}  // namespace papertrack::evaluation
