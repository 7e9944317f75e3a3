#include "papertrack/evaluation/true_paper_state.hpp"

#include "papertrack/models/surface_grid.hpp"
#include "papertrack/models/surface_pose.hpp"

namespace papertrack::evaluation {

models::PaperState paper_state_on(const SurfacePoint& surface_m, const markers::SheetLayout& layout,
                                  double time_s) {
  const markers::SheetSpec& spec = layout.spec();
  const Eigen::Vector2i size = models::grid_size_for(layout);
  models::PaperState state;
  state.kind = models::ModelKind::kPhysics;
  state.initialised = true;
  state.stale = false;
  state.surface = models::make_paper_grid(spec, size.x(), size.y());
  for (std::size_t i = 0; i < state.surface.nodes_m.size(); ++i)
    state.surface.nodes_m[i] = surface_m(state.surface.paper_mm[i]);
  models::update_normals(state.surface);
  state.markers = models::initial_marker_states(layout);
  const std::vector<Eigen::Vector2d> centres = models::marker_centres_mm(layout);
  for (std::size_t i = 0; i < state.markers.size(); ++i) {
    models::MarkerState& marker = state.markers[i];
    marker.seen = true;
    marker.world_T_marker = models::surface_pose(state.surface, centres[i]);
    marker.world_T_marker.translation() = surface_m(centres[i]);
  }
  state.world_T_sheet = models::sheet_frame(state.surface, spec);
  state.face_up = models::face_up(state.world_T_sheet);
  state.data_time_s = time_s;
  state.updates = 1;
  return state;
}

models::PaperState true_paper_state(const sim::SheetMesh& truth, const markers::SheetLayout& layout,
                                    double time_s) {
  return paper_state_on(
      [&truth](const Eigen::Vector2d& paper_mm) {
        return truth.point_m(paper_mm.x(), paper_mm.y());
      },
      layout, time_s);
}

}  // namespace papertrack::evaluation
