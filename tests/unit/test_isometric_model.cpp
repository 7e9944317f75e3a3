// The isometric paper model against the synthetic world's exact ground truth (default rig): flat,
// bent and partly hidden sheets, warm starts, and bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "papertrack/models/isometric_model.hpp"
#include "papertrack/models/surface_grid.hpp"
#include "papertrack/sim/ground_truth.hpp"
#include "papertrack/sim/scenario.hpp"
#include "papertrack/sim/sheet_shapes.hpp"
#include "support/dot_rays.hpp"

namespace papertrack::models {
namespace {

using testing::model_frame;
using testing::ModelFrame;
using testing::standard_layout;
using testing::surface_rms_error_m;
using testing::truth_scene;

// Every other marker of each row, shifted by one on alternate rows (half of the 30), or the
// markers of the lower half of the sheet.
std::vector<int> checkerboard_half() {
  std::vector<int> ids;
  for (const markers::PlacedMarker& m : standard_layout().markers())
    if ((m.col + m.row) % 2 == 0) ids.push_back(m.id);
  return ids;
}
std::vector<int> lower_half() {
  std::vector<int> ids;
  for (const markers::PlacedMarker& m : standard_layout().markers())
    if (m.row >= standard_layout().spec().rows / 2) ids.push_back(m.id);
  return ids;
}

TEST(IsometricModel, FlatSheetWithinAMillimetreAndInextensible) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    IsometricModel model(standard_layout());
    const ModelFrame f = model_frame(truth_scene("flat", seed), 0.2, seed);
    const PaperState& s = model.update(f.input());
    EXPECT_FALSE(s.stale);
    EXPECT_TRUE(s.initialised);
    EXPECT_EQ(s.kind, ModelKind::kIsometric);
    EXPECT_LE(surface_rms_error_m(s.surface, f.scene.state), 1.0e-3) << seed;
    EXPECT_LE(testing::max_edge_strain(s.surface), 0.01) << seed;
  }
}

TEST(IsometricModel, OutputIsTheFourQuadsPerMarkerGridWithEveryMarker) {
  IsometricModel model(standard_layout());
  const ModelFrame f = model_frame(truth_scene("cylinder", 1), 0.2, 1);
  const PaperState& s = model.update(f.input());
  const Eigen::Vector2i size = grid_size_for(standard_layout(), 4);
  EXPECT_EQ(s.surface.cols, size.x());
  EXPECT_EQ(s.surface.rows, size.y());
  ASSERT_EQ(s.surface.nodes_m.size(), s.surface.paper_mm.size());
  ASSERT_EQ(s.surface.normals.size(), s.surface.paper_mm.size());
  ASSERT_EQ(s.markers.size(), standard_layout().markers().size());
  int seen = 0;
  for (const MarkerState& m : s.markers) {
    const markers::PlacedMarker* placed = standard_layout().find(m.id);
    ASSERT_NE(placed, nullptr);
    const geometry::Pose3 truth = testing::true_world_T_marker(f.scene.state, *placed);
    EXPECT_LE((m.world_T_marker.translation() - truth.translation()).norm(), 2e-3) << m.id;
    EXPECT_LE(testing::rotation_error_deg(m.world_T_marker.linear(), truth.linear()), 2.0) << m.id;
    seen += m.seen ? 1 : 0;
  }
  EXPECT_EQ(seen, static_cast<int>(f.poses.size()));
  // The observed centres agree with the model's (the residual figure).
  EXPECT_GT(s.residual_rms_m, 0.0);
  EXPECT_LE(s.residual_rms_m, 1e-3);
  EXPECT_EQ(s.face_up, markers::Face::kFront);
  EXPECT_GT(s.update_duration_s, 0.0);
  EXPECT_EQ(s.updates, 1u);
}

TEST(IsometricModel, FlippedSheetHasItsBackUp) {
  IsometricModel model(standard_layout());
  const ModelFrame f = model_frame(truth_scene("flipped", 1), 0.2, 1);
  const PaperState& s = model.update(f.input());
  EXPECT_EQ(s.face_up, markers::Face::kBack);
  EXPECT_LE(surface_rms_error_m(s.surface, f.scene.state), 1.0e-3);
}

TEST(IsometricModel, BentSheetsWithinTwoMillimetres) {
  for (const char* scenario : {"cylinder", "s_bend", "hanging"}) {
    for (std::uint32_t seed : {1u, 2u}) {
      IsometricModel model(standard_layout());
      const ModelFrame f = model_frame(truth_scene(scenario, seed), 0.2, seed);
      const PaperState& s = model.update(f.input());
      EXPECT_LE(surface_rms_error_m(s.surface, f.scene.state), 2.0e-3) << scenario << seed;
      EXPECT_LE(testing::max_edge_strain(s.surface), 0.01) << scenario << seed;
    }
  }
}

// A still sheet bent to a 10 cm radius (a trough across its short side, edges raised, either
// face up): the first frame must be right at once, also on the rim beyond the outermost markers,
// where no dot is (issue 14, item 2: it was 20-35 mm off there and settled only after frames).
testing::TruthScene trough_scene(markers::Face face, double radius_mm, double across_rad) {
  const markers::SheetSpec& spec = standard_layout().spec();
  const double w = spec.width_mm, h = spec.height_mm;
  sim::GeneratorBend bend;
  bend.origin_mm = {0.5 * w, 0.5 * h};
  bend.across_angle_rad = across_rad;
  const double up = face == markers::Face::kFront ? 1.0 : -1.0;
  bend.profile = sim::BendProfile({{-w - h, w + h, up / radius_mm}});
  testing::TruthScene scene;
  scene.state.sheet =
      sim::bent_mesh(w, h, 43, 60, sim::table_placement(w, h, 0.02, -0.03, 0.3, face), bend);
  sim::rest_on_table(scene.state.sheet);
  scene.truth =
      sim::compute_ground_truth(scene.state, standard_layout(), testing::default_cameras());
  return scene;
}

// Largest node error (m) beyond the outermost marker centres (the rim), and inside them.
std::pair<double, double> rim_and_interior_error_m(const SurfaceGrid& grid,
                                                   const sim::WorldState& truth) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const markers::PlacedMarker& m : standard_layout().markers()) {
    x0 = std::min(x0, m.center_mm.x), x1 = std::max(x1, m.center_mm.x);
    y0 = std::min(y0, m.center_mm.y), y1 = std::max(y1, m.center_mm.y);
  }
  double rim = 0.0, interior = 0.0;
  for (std::size_t i = 0; i < grid.nodes_m.size(); ++i) {
    const Eigen::Vector2d p = grid.paper_mm[i];
    const double e = (grid.nodes_m[i] - truth.sheet.point_m(p.x(), p.y())).norm();
    const bool outside = p.x() < x0 || p.x() > x1 || p.y() < y0 || p.y() > y1;
    (outside ? rim : interior) = std::max(outside ? rim : interior, e);
  }
  return {rim, interior};
}

// The frame with only the views of cameras 0 .. n-1: what the tracker fuses after the n-th
// camera of a frame set has delivered (papertrack-reconstruct, a restarted modeller).
ModelFrame first_cameras(const ModelFrame& all, std::size_t n) {
  ModelFrame f = all;
  std::erase_if(f.observations,
                [&](const estimation::MarkerObservation& o) { return o.camera_index >= n; });
  estimation::PoseEstimator estimator(testing::default_cameras());  // owns the poses
  const auto poses = estimator.estimate(f.observations);
  f.poses.assign(poses.begin(), poses.end());
  f.rays = testing::dot_rays(f.observations);
  return f;
}

TEST(IsometricModel, FirstFrameOfAStronglyCurvedSheetIsRightAtTheRim) {
  // Troughs of radius 12 cm along the long side (the rim was 36-41 mm off) and 10 cm across the
  // short one, either face up.
  for (const auto& [radius_mm, across_rad] : {std::pair{120.0, 0.5 * M_PI}, std::pair{100.0, 0.0}})
    for (const markers::Face face : {markers::Face::kFront, markers::Face::kBack}) {
      const ModelFrame all = model_frame(trough_scene(face, radius_mm, across_rad), 0.2, 3);
      // One camera after the other, as one frame set is delivered: the cold start comes from the
      // first camera alone.
      IsometricModel model(standard_layout());
      for (std::size_t n = 1; n <= testing::default_cameras().size(); ++n)
        model.update(first_cameras(all, n).input());
      const auto [rim, interior] = rim_and_interior_error_m(model.state().surface, all.scene.state);
      EXPECT_LE(interior, 2.0e-3) << radius_mm << " mm, face " << static_cast<int>(face);
      EXPECT_LE(rim, 3.0e-3) << radius_mm << " mm, face " << static_cast<int>(face);
    }
}

TEST(IsometricModel, FollowsABendAcrossTheMeshDiagonal) {
  // A corner of the sheet lifted about a fold at 45 degrees to its edges, radius 30 mm (as a
  // hanging sheet's corners roll, docs/pickup.md "Held-sheet model errors"), seen by two cameras:
  // the fold crosses the solve mesh's quads along their diagonals. With both diagonals as stiff as
  // the edges (shear_sigma_m = stretch_sigma_m) each quad was rigid, the mesh could bend only
  // along its rows and columns, and it was 2.0 mm RMS off (0.70 mm with all five cameras); with
  // soft diagonals 0.53 mm (0.38 mm).
  const markers::SheetSpec& spec = standard_layout().spec();
  const double w = spec.width_mm, h = spec.height_mm;
  const double radius_mm = 30.0, s0_mm = 60.0;  // the fold starts 60 mm from the centre
  sim::GeneratorBend bend;
  bend.origin_mm = {0.5 * w, 0.5 * h};
  bend.across_angle_rad = 0.25 * M_PI;
  bend.profile = sim::BendProfile({{s0_mm, s0_mm + radius_mm * M_PI / 3.0, 1.0 / radius_mm}});
  testing::TruthScene scene;
  scene.state.sheet = sim::bent_mesh(
      w, h, 43, 60, sim::table_placement(w, h, 0.0, 0.0, 0.3, markers::Face::kFront), bend);
  sim::rest_on_table(scene.state.sheet);
  scene.truth =
      sim::compute_ground_truth(scene.state, standard_layout(), testing::default_cameras());
  const ModelFrame all = model_frame(scene, 0.2, 5);
  for (const std::size_t cameras : {2u, 5u}) {
    const ModelFrame frame = first_cameras(all, cameras);
    IsometricModel model(standard_layout());
    for (int k = 0; k < 5; ++k)
      model.update(frame.input());
    const double rms = surface_rms_error_m(model.state().surface, scene.state);
    EXPECT_LE(rms, cameras == 2 ? 1.0e-3 : 0.6e-3) << cameras;
    // The soft diagonals let the quads shear where the fold crosses them (2.6 % at most on the
    // output grid's edges; the edges of the solve mesh keep their lengths).
    EXPECT_LE(testing::max_edge_strain(model.state().surface), 0.03) << cameras;
  }
}

TEST(IsometricModel, HalfTheMarkersHiddenWithinThreeMillimetres) {
  // Every other marker hidden from every camera, from the first frame on.
  for (const char* scenario : {"flat", "cylinder", "s_bend", "hanging"}) {
    IsometricModel model(standard_layout());
    const ModelFrame f = model_frame(truth_scene(scenario, 1), 0.2, 1, checkerboard_half());
    const PaperState& s = model.update(f.input());
    EXPECT_LE(surface_rms_error_m(s.surface, f.scene.state), 3.0e-3) << scenario;
    EXPECT_LE(testing::max_edge_strain(s.surface), 0.01) << scenario;
    int seen = 0;
    for (const MarkerState& m : s.markers)
      seen += m.seen ? 1 : 0;
    EXPECT_LE(seen, 15) << scenario;
  }
}

TEST(IsometricModel, KeepsTheShapeWhereMarkersBecomeHidden) {
  // Seen whole, then the lower half is covered while the sheet slides on: the hidden half keeps
  // its shape and follows the seen half.
  const auto scenario = sim::make_scenario("slide", 1);
  IsometricModel model(standard_layout());
  double worst = 0.0, worst_without_memory = 0.0;
  for (int k = 0; k <= 20; ++k) {
    const double t = scenario->duration_s() * k / 40.0;
    const testing::TruthScene scene = testing::truth_scene(*scenario, t);
    const bool covered = k > 5;
    const ModelFrame f = model_frame(scene, 0.2, 10u + static_cast<std::uint32_t>(k),
                                     covered ? lower_half() : std::vector<int>{});
    const PaperState& s = model.update(f.input());
    ASSERT_FALSE(s.stale);
    if (!covered) continue;
    worst = std::max(worst, surface_rms_error_m(s.surface, f.scene.state));
    IsometricModel fresh(standard_layout());
    worst_without_memory = std::max(
        worst_without_memory, surface_rms_error_m(fresh.update(f.input()).surface, f.scene.state));
  }
  std::printf("slide, lower half covered: worst %.3f mm with memory, %.3f mm from scratch\n",
              worst * 1e3, worst_without_memory * 1e3);
  EXPECT_LE(worst, 3.0e-3);

  // A bent sheet: its covered half cannot be guessed from the seen half alone (the cold start
  // continues it flat), but the model remembers it.
  const ModelFrame whole = model_frame(truth_scene("cylinder", 1), 0.2, 1);
  IsometricModel remembering(standard_layout());
  remembering.update(whole.input());
  const ModelFrame half = model_frame(truth_scene("cylinder", 1), 0.2, 2, lower_half());
  double remembered = 0.0;
  for (int k = 0; k < 10; ++k)
    remembered = surface_rms_error_m(remembering.update(half.input()).surface, half.scene.state);
  IsometricModel fresh(standard_layout());
  const double guessed = surface_rms_error_m(fresh.update(half.input()).surface, half.scene.state);
  std::printf("cylinder, lower half covered: %.3f mm remembered, %.3f mm from scratch\n",
              remembered * 1e3, guessed * 1e3);
  EXPECT_LE(remembered, 1.0e-3);
  EXPECT_GT(guessed, 3.0 * remembered);
}

// The markers whose true centre is more than `height_m` above the table.
std::vector<int> raised_markers(const testing::TruthScene& scene, double height_m) {
  std::vector<int> ids;
  for (const markers::PlacedMarker& m : standard_layout().markers())
    if (testing::true_world_T_marker(scene.state, m).translation().z() > height_m)
      ids.push_back(m.id);
  return ids;
}

TEST(IsometricModel, RecoversARegionFirstGuessedWhileHidden) {
  // The pipeline's hanging sheet: the first camera to deliver sees only the part on the table, so
  // the cold start guesses the raised part flat on the table (tens of mm off); then every camera
  // sees it. The rays of the raised part are then hundreds of pixels off, where the Huber loss
  // gives them almost no weight against a memory of the guess: the model crept ~1 mm per update
  // and was still 50 mm off after 40 updates (bench/model_accuracy). Nodes no camera had seen keep
  // no memory and are solved to convergence when cameras first see them.
  for (std::uint32_t seed : {1u, 2u}) {
    const testing::TruthScene scene = truth_scene("hanging", seed);
    const std::vector<int> raised = raised_markers(scene, 0.01);
    ASSERT_GE(raised.size(), 6u) << seed;
    const ModelFrame on_table = model_frame(scene, 0.2, seed, raised);
    const ModelFrame whole = model_frame(scene, 0.2, seed + 10);
    IsometricModel model(standard_layout());
    const double guessed = surface_rms_error_m(model.update(on_table.input()).surface, scene.state);
    EXPECT_GT(guessed, 20e-3) << seed;  // the cold start cannot know the raised part
    const double error = surface_rms_error_m(model.update(whole.input()).surface, scene.state);
    EXPECT_LE(error, 1.5e-3) << seed;  // at once
    EXPECT_LE(testing::max_edge_strain(model.state().surface), 0.01) << seed;
  }
}

TEST(IsometricModel, ReseedsARegionThatMovedFarFromItsMemory) {
  // Every node seen by several cameras on a flat sheet, then the sheet peeled up from one edge
  // between two updates (a fast deformation): the memory holds the wrong shape where the rays,
  // far off, have little weight under the Huber loss. Re-seeding starts that region afresh, so
  // the first update after the jump is right; without it the model creeps over several updates.
  for (std::uint32_t seed : {1u, 2u}) {
    const auto pickup = sim::make_scenario("pickup", seed);
    const ModelFrame flat = model_frame(testing::truth_scene(*pickup, 0.0), 0.2, seed);
    ModelFrame peeled = model_frame(testing::truth_scene(*pickup, 2.0), 0.2, seed + 10);
    // Only the (camera, marker) views of the flat frame: no node is seen by a new camera, so the
    // growth of support (RecoversARegionFirstGuessedWhileHidden) does not apply; re-seeding must.
    std::erase_if(peeled.observations, [&](const estimation::MarkerObservation& o) {
      return std::none_of(flat.observations.begin(), flat.observations.end(), [&](const auto& f) {
        return f.camera_index == o.camera_index && f.marker_id == o.marker_id;
      });
    });
    estimation::PoseEstimator estimator(testing::default_cameras());  // owns the poses
    const auto poses = estimator.estimate(peeled.observations);
    peeled.poses.assign(poses.begin(), poses.end());
    peeled.rays = testing::dot_rays(peeled.observations);
    IsometricOptions no_reseed;
    no_reseed.reseed_px = 1e9;
    no_reseed.reseed_distance_m = 1e9;
    IsometricModel model(standard_layout());
    IsometricModel stuck(standard_layout(), no_reseed);
    model.update(flat.input());
    stuck.update(flat.input());
    const double error =
        surface_rms_error_m(model.update(peeled.input()).surface, peeled.scene.state);
    EXPECT_GE(model.last_solve().markers_reseeded, 1) << seed;
    const double stuck_error =
        surface_rms_error_m(stuck.update(peeled.input()).surface, peeled.scene.state);
    EXPECT_LE(error, 1.5e-3) << seed;
    EXPECT_GT(stuck_error, 3.0 * error) << seed;
    model.update(peeled.input());
    EXPECT_EQ(model.last_solve().markers_reseeded, 0) << seed;  // converged: memory again
    EXPECT_LE(testing::max_edge_strain(model.state().surface), 0.01) << seed;
  }
}

TEST(IsometricModel, AStillSheetStaysStillWithFewMarkersSeen) {
  // Seen whole, then only the two rows of markers at one end for ten updates of fresh noise: the
  // rigid motion of the remembered shape is fitted to all the rays, so the hidden part does not
  // swing with the noise of the few observed centres (0.63 mm from the centres alone here, 1-3 mm
  // in the pipeline's flat sheet with 75 % hidden: docs/isometric.md).
  for (const char* scenario : {"flat", "cylinder"}) {
    const testing::TruthScene scene = truth_scene(scenario, 4);
    std::vector<int> hidden;
    for (const markers::PlacedMarker& m : standard_layout().markers())
      if (m.row >= 2) hidden.push_back(m.id);  // 20 of 30
    IsometricModel model(standard_layout());
    model.update(model_frame(scene, 0.5, 40).input());
    double worst = 0.0;
    for (std::uint32_t k = 0; k < 10; ++k) {
      const ModelFrame f = model_frame(scene, 0.5, 41 + k, hidden);
      worst = std::max(worst, surface_rms_error_m(model.update(f.input()).surface, scene.state));
    }
    std::printf("%s, 20 of 30 markers hidden: worst %.3f mm\n", scenario, worst * 1e3);
    EXPECT_LE(worst, 0.55e-3) << scenario;
  }
}

TEST(IsometricModel, NoNodeBelowTheTable) {
  // Sheets resting on the table with half the markers hidden and noisy dots: without the table
  // term nodes sink below it; with it they do not, and the fit is no worse. (Not the crease: its
  // 5 mm fold is sharper than the solve mesh, whose nodes next to it dip below the table to bend
  // the bilinear surface through the dots; docs/isometric.md.)
  for (const char* scenario : {"flat", "cylinder", "s_bend", "hanging"}) {
    const ModelFrame f = model_frame(truth_scene(scenario, 3), 0.5, 3, checkerboard_half());
    IsometricModel model(standard_layout());
    IsometricOptions o;
    o.table_plane = false;
    IsometricModel free_model(standard_layout(), o);
    const PaperState& s = model.update(f.input());
    free_model.update(f.input());
    double lowest = INFINITY, lowest_free = INFINITY;
    for (const Eigen::Vector3d& x : s.surface.nodes_m)
      lowest = std::min(lowest, x.z());
    for (const Eigen::Vector3d& x : free_model.state().surface.nodes_m)
      lowest_free = std::min(lowest_free, x.z());
    std::printf("%s: lowest node %.3f mm (%.3f mm without the table)\n", scenario, lowest * 1e3,
                lowest_free * 1e3);
    EXPECT_GE(lowest, -0.1e-3) << scenario;
    EXPECT_LE(surface_rms_error_m(s.surface, f.scene.state),
              surface_rms_error_m(free_model.state().surface, f.scene.state) + 0.02e-3)
        << scenario;
  }
}

TEST(IsometricModel, WarmStartConvergesAndTracksMotion) {
  const auto scenario = sim::make_scenario("bend_grow", 2);
  IsometricModel model(standard_layout());
  for (int k = 0; k <= 12; ++k) {
    const double t = scenario->duration_s() * k / 12.0;
    const testing::TruthScene scene = testing::truth_scene(*scenario, t);
    const ModelFrame f = model_frame(scene, 0.2, 20u + static_cast<std::uint32_t>(k));
    const PaperState& s = model.update(f.input());
    EXPECT_EQ(model.last_solve().warm, k > 0);
    EXPECT_LE(model.last_solve().final_cost, model.last_solve().initial_cost);
    EXPECT_LE(model.last_solve().iterations, model.options().warm_iterations + (k == 0 ? 100 : 0));
    EXPECT_LE(surface_rms_error_m(s.surface, f.scene.state), 1.5e-3) << t;
    EXPECT_LE(model.last_solve().data_rms_px, 1.0) << t;
  }
  // Updates on one frame converge: each moves the nodes less than the one before, to a standstill.
  const ModelFrame f = model_frame(truth_scene("cylinder", 3), 0.2, 3);
  IsometricModel still(standard_layout());
  std::vector<Eigen::Vector3d> last = still.update(f.input()).surface.nodes_m;
  double previous_move = INFINITY;
  for (int i = 0; i < 6; ++i) {
    const std::vector<Eigen::Vector3d>& now = still.update(f.input()).surface.nodes_m;
    double move = 0.0;
    for (std::size_t k = 0; k < now.size(); ++k)
      move = std::max(move, (now[k] - last[k]).norm());
    EXPECT_LE(move, previous_move * 1.01 + 1e-7) << i;
    previous_move = move;
    last = now;
  }
  EXPECT_LE(previous_move, 0.05e-3);
  EXPECT_LE(still.last_solve().data_rms_px, 0.5);
}

TEST(IsometricModel, CeresFindsTheSameSolution) {
  const ModelFrame f = model_frame(truth_scene("s_bend", 1), 0.2, 1);
  IsometricModel own(standard_layout());
  IsometricOptions o;
  o.solver = IsometricSolver::kCeres;
  IsometricModel ceres(standard_layout(), o);
  for (int i = 0; i < 3; ++i) {
    own.update(f.input());
    ceres.update(f.input());
  }
  const PaperState& a = own.state();
  const PaperState& b = ceres.state();
  ASSERT_FALSE(b.stale);
  double worst = 0.0;
  for (std::size_t i = 0; i < a.surface.nodes_m.size(); ++i)
    worst = std::max(worst, (a.surface.nodes_m[i] - b.surface.nodes_m[i]).norm());
  EXPECT_LE(worst, 0.1e-3);
  EXPECT_LE(surface_rms_error_m(b.surface, f.scene.state), 2.0e-3);
}

TEST(IsometricModel, BlockCholeskyFindsTheSameSolutionAsSimplicialLdlt) {
  // The block-sparse Cholesky solves the same normal equations as the scalar SimplicialLDLT it
  // replaced: the same iterates up to rounding, cold and warm, with markers hidden, and with the
  // wider pattern of third differences on a finer mesh.
  IsometricOptions third_order;
  third_order.curvature_change_sigma_per_m2 = 300.0;
  third_order.solve_quads_per_marker = 3;
  for (const auto& [scenario, options] :
       {std::pair{"s_bend", IsometricOptions{}}, std::pair{"corner_curl", IsometricOptions{}},
        std::pair{"hanging", IsometricOptions{}}, std::pair{"cylinder", third_order}}) {
    IsometricOptions scalar_options = options;
    scalar_options.linear_solver = IsometricLinearSolver::kSimplicialLdlt;
    const ModelFrame f = model_frame(truth_scene(scenario, 2), 0.2, 2);
    const ModelFrame hidden = model_frame(truth_scene(scenario, 2), 0.2, 3, lower_half());
    IsometricModel block(standard_layout(), options);
    IsometricModel scalar(standard_layout(), scalar_options);
    for (const ModelFrame* frame : {&f, &f, &hidden, &hidden, &f}) {
      const PaperState& a = block.update(frame->input());
      const PaperState& b = scalar.update(frame->input());
      ASSERT_FALSE(a.stale) << scenario;
      ASSERT_FALSE(b.stale) << scenario;
      EXPECT_EQ(block.last_solve().iterations, scalar.last_solve().iterations) << scenario;
      double worst = 0.0;
      for (std::size_t i = 0; i < a.surface.nodes_m.size(); ++i)
        worst = std::max(worst, (a.surface.nodes_m[i] - b.surface.nodes_m[i]).norm());
      EXPECT_LE(worst, 1e-6) << scenario;
    }
  }
}

TEST(IsometricModel, PosesAloneAreEnough) {
  // Without rays the poses' dots are the data.
  ModelFrame f = model_frame(truth_scene("cylinder", 2), 0.2, 2);
  f.rays.clear();
  IsometricModel model(standard_layout());
  const PaperState& s = model.update(f.input());
  EXPECT_FALSE(s.stale);
  EXPECT_GT(model.last_solve().points_used, 0);
  EXPECT_LE(surface_rms_error_m(s.surface, f.scene.state), 2.0e-3);
}

TEST(IsometricModel, BadInputKeepsTheLastStateAndSaysStale) {
  IsometricModel model(standard_layout());
  // Nothing yet: stale and not initialised.
  EXPECT_TRUE(model.update({}).stale);
  EXPECT_FALSE(model.state().initialised);

  const ModelFrame f = model_frame(truth_scene("cylinder", 1), 0.2, 1);
  model.update(f.input());
  ASSERT_FALSE(model.state().stale);
  const std::vector<Eigen::Vector3d> good = model.state().surface.nodes_m;
  const auto unchanged = [&] {
    const PaperState& s = model.state();
    EXPECT_TRUE(s.stale);
    EXPECT_TRUE(s.initialised);
    EXPECT_EQ(s.updates, 1u);
    ASSERT_EQ(s.surface.nodes_m.size(), good.size());
    for (std::size_t i = 0; i < good.size(); ++i)
      EXPECT_EQ(s.surface.nodes_m[i], good[i]);
  };

  model.update({});  // no data
  unchanged();

  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<estimation::MarkerPose> poses = f.poses;
  std::vector<DotRay> rays = f.rays;
  for (auto& p : poses)
    p.world_T_marker.translation().x() = nan;
  for (auto& r : rays)
    r.direction.y() = nan;
  model.update({1.0, poses, rays});  // NaN everywhere
  unchanged();

  poses = f.poses;
  rays = f.rays;
  for (auto& p : poses)
    p.marker_id = 100000 + p.marker_id;
  for (auto& r : rays)
    r.marker_id = -1 - r.marker_id;
  model.update({1.0, poses, rays});  // unknown ids
  unchanged();
  EXPECT_EQ(model.last_solve().rays_rejected, static_cast<int>(rays.size()));

  rays = f.rays;
  for (auto& r : rays) {
    r.focal_px = 0.0;  // a degenerate camera
    r.paper_mm = {1e9, 1e9};
  }
  model.update({1.0, {}, rays});
  unchanged();

  // Good data again: fresh, not stale.
  EXPECT_FALSE(model.update(f.input()).stale);
  EXPECT_EQ(model.state().updates, 2u);

  model.reset();
  EXPECT_FALSE(model.state().initialised);
  EXPECT_FALSE(model.update(f.input()).stale);
}

TEST(IsometricModel, OptionsOutOfRangeAreRefused) {
  IsometricOptions o;
  o.solve_quads_per_marker = 0;
  EXPECT_THROW(IsometricModel(standard_layout(), o), std::invalid_argument);
  o = {};
  o.huber_px = 0.0;
  EXPECT_THROW(IsometricModel(standard_layout(), o), std::invalid_argument);
  o = {};
  o.stretch_sigma_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(IsometricModel(standard_layout(), o), std::invalid_argument);
  o = {};
  o.shear_sigma_m = 0.0;
  EXPECT_THROW(IsometricModel(standard_layout(), o), std::invalid_argument);
  o = {};
  o.warm_iterations = 0;
  EXPECT_THROW(IsometricModel(standard_layout(), o), std::invalid_argument);
}

}  // namespace
}  // namespace papertrack::models
