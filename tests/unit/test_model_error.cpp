// The model-error figures against the simulator's truth: zero for a state made from the truth,
// exactly the offset for a shifted one, stretch seen in the edges, seen and hidden split.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "papertrack/evaluation/model_error.hpp"
#include "papertrack/models/surface_grid.hpp"
#include "papertrack/sim/scenario.hpp"

namespace papertrack::evaluation {
namespace {

const markers::SheetLayout kLayout = markers::SheetLayout::make({});

// A state whose nodes and markers sit exactly on the true sheet.
models::PaperState state_from_truth(const sim::SheetMesh& truth) {
  models::PaperState state;
  const auto size = models::grid_size_for(kLayout);
  state.surface = models::make_paper_grid(kLayout.spec(), size.x(), size.y());
  for (std::size_t i = 0; i < state.surface.nodes_m.size(); ++i)
    state.surface.nodes_m[i] =
        truth.point_m(state.surface.paper_mm[i].x(), state.surface.paper_mm[i].y());
  for (const auto& m : kLayout.markers()) {
    models::MarkerState ms;
    ms.id = m.id;
    ms.seen = m.id % 2 == 0;
    const Eigen::Vector3d z = -truth.front_normal(m.center_mm.x, m.center_mm.y);
    ms.world_T_marker.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), z).toRotationMatrix();
    ms.world_T_marker.translation() = truth.point_m(m.center_mm.x, m.center_mm.y);
    state.markers.push_back(ms);
  }
  return state;
}

sim::SheetMesh truth_of(const char* scenario) {
  return sim::make_scenario(scenario, 3)->at(0.0).sheet;
}

TEST(ModelError, ZeroForTheTruthItself) {
  const auto truth = truth_of("cylinder");
  const auto e = model_error(state_from_truth(truth), truth, kLayout);
  EXPECT_LT(e.surface_rms_mm, 1e-9);
  EXPECT_LT(e.center_max_mm, 1e-9);
  EXPECT_LT(e.marker_normal_rms_deg, 1e-3);
  EXPECT_LT(e.edge_max_percent, 0.5);  // chords of the bent sheet are a little shorter than arcs
  EXPECT_EQ(e.seen_markers + e.hidden_markers, static_cast<int>(kLayout.markers().size()));
  int even = 0;
  for (const auto& m : kLayout.markers())
    even += m.id % 2 == 0;
  EXPECT_EQ(e.seen_markers, even);
}

TEST(ModelError, AShiftShowsAsItsLength) {
  const auto truth = truth_of("flat");
  auto state = state_from_truth(truth);
  for (auto& x : state.surface.nodes_m)
    x.z() += 0.002;
  for (std::size_t i = 0; i < state.markers.size(); ++i)
    if (!state.markers[i].seen) state.markers[i].world_T_marker.translation().x() += 0.003;
  const auto e = model_error(state, truth, kLayout);
  EXPECT_NEAR(e.surface_rms_mm, 2.0, 1e-9);
  EXPECT_NEAR(e.surface_max_mm, 2.0, 1e-9);
  EXPECT_NEAR(e.hidden_center_rms_mm, 3.0, 1e-9);
  EXPECT_NEAR(e.seen_center_rms_mm, 0.0, 1e-9);
  EXPECT_NEAR(e.edge_max_percent, 0.0, 1e-9);  // a rigid shift keeps every length
}

TEST(ModelError, StretchShowsInTheEdges) {
  const auto truth = truth_of("flat");
  auto state = state_from_truth(truth);
  const Eigen::Vector3d c = state.surface.nodes_m.front();
  for (auto& x : state.surface.nodes_m)
    x = c + 1.02 * (x - c);
  const auto e = model_error(state, truth, kLayout);
  EXPECT_NEAR(e.edge_rms_percent, 2.0, 1e-6);
  EXPECT_GT(e.surface_max_mm, 5.0);
}

TEST(ModelError, RefusesAStateWithoutASurfaceOrAnotherPaper) {
  const auto truth = truth_of("flat");
  EXPECT_THROW(model_error(models::PaperState{}, truth, kLayout), std::invalid_argument);
  auto other = truth;
  other.width_mm = 200;
  EXPECT_THROW(model_error(state_from_truth(truth), other, kLayout), std::invalid_argument);
}

TEST(ErrorAccumulator, RmsOverFramesAndMaxOfMaxima) {
  ErrorAccumulator acc;
  ModelError a, b;
  a.surface_rms_mm = 3;
  a.surface_max_mm = 5;
  b.surface_rms_mm = 4;
  b.surface_max_mm = 9;
  acc.add(a);
  acc.add(b);
  EXPECT_EQ(acc.frames, 2);
  EXPECT_NEAR(acc.summary().surface_rms_mm, std::sqrt(12.5), 1e-12);
  EXPECT_EQ(acc.summary().surface_max_mm, 9);
}

}  // namespace
}  // namespace papertrack::evaluation
