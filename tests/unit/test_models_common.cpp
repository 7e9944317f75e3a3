// The grid every model shares (surface_grid.hpp, surface_pose.hpp) and the model factory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "papertrack/models/make_model.hpp"
#include "papertrack/models/node_confidence.hpp"
#include "papertrack/models/surface_grid.hpp"
#include "papertrack/models/surface_pose.hpp"
#include "support/pose_truth.hpp"

namespace papertrack {
namespace {

using models::SurfaceGrid;

TEST(SurfaceGrid, FlatGridSpansThePaper) {
  const auto& layout = testing::standard_layout();
  const Eigen::Vector2i size = models::grid_size_for(layout);
  EXPECT_EQ(size, Eigen::Vector2i(21, 25));  // 4 x 4 quads per marker on the 5 x 6 sheet
  const SurfaceGrid g = models::make_paper_grid(layout.spec(), size.x(), size.y());
  ASSERT_EQ(g.nodes_m.size(), 21u * 25u);
  EXPECT_TRUE(g.paper_mm.front().isZero());
  EXPECT_NEAR(g.paper_mm.back().x(), 210.0, 1e-12);
  EXPECT_NEAR(g.paper_mm.back().y(), 297.0, 1e-12);
  EXPECT_NEAR((g.nodes_m[22] - Eigen::Vector3d(10.5e-3, 12.375e-3, 0)).norm(), 0, 1e-12);
  EXPECT_THROW(models::make_paper_grid(layout.spec(), 1, 5), std::invalid_argument);
}

TEST(SurfaceGrid, NormalsOfATiltedPlaneAndTheFlatFrame) {
  const auto& layout = testing::standard_layout();
  SurfaceGrid g = models::make_paper_grid(layout.spec(), 21, 25);
  models::update_normals(g);
  for (const auto& n : g.normals)
    EXPECT_NEAR((n - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
  // As made, paper z is world z: the back faces up; x of the sheet frame is the long edge (paper
  // y).
  const models::Pose3 flat = models::sheet_frame(g, layout.spec());
  EXPECT_EQ(models::face_up(flat), markers::Face::kBack);
  EXPECT_NEAR((flat.translation() - Eigen::Vector3d(0.105, 0.1485, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((flat.linear().col(0) - Eigen::Vector3d::UnitY()).norm(), 0, 1e-9);
  EXPECT_NEAR((flat.linear().col(2) + Eigen::Vector3d::UnitZ()).norm(), 0, 1e-9);

  // Rotate the whole grid about world x by 30 degrees: normals and frame rotate with it.
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (auto& x : g.nodes_m)
    x = r * x;
  models::update_normals(g);
  for (const auto& n : g.normals)
    EXPECT_NEAR((n - r.col(2)).norm(), 0, 1e-9);
  const models::Pose3 tilted = models::sheet_frame(g, layout.spec());
  EXPECT_NEAR((tilted.linear() - r * flat.linear()).norm(), 0, 1e-9);
  // Upside down: the front faces up.
  const Eigen::Matrix3d flip = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (auto& x : g.nodes_m)
    x = flip * r.transpose() * x;
  EXPECT_EQ(models::face_up(models::sheet_frame(g, layout.spec())), markers::Face::kFront);
}

TEST(SurfaceGrid, SurfacePointPassesThroughTheNodesAndClampsToThePaper) {
  const auto& layout = testing::standard_layout();
  SurfaceGrid g = models::make_paper_grid(layout.spec(), 5, 4);
  const geometry::RegularGrid rg = models::regular_grid(g);
  EXPECT_EQ(rg.cols, 5);
  EXPECT_EQ(rg.rows, 4);
  EXPECT_TRUE(rg.origin_mm.isZero());
  EXPECT_NEAR((rg.extent_mm - Eigen::Vector2d(210, 297)).norm(), 0, 1e-12);
  // A bumpy sheet: every node at its own height.
  for (std::size_t i = 0; i < g.nodes_m.size(); ++i)
    g.nodes_m[i].z() = 0.01 * std::sin(1.7 * static_cast<double>(i));
  for (std::size_t i = 0; i < g.nodes_m.size(); ++i)
    EXPECT_NEAR((models::surface_point_m(g, g.paper_mm[i]) - g.nodes_m[i]).norm(), 0, 1e-12);
  // Off the paper: the nearest point of its edge (here the corner node (0, rows - 1)).
  EXPECT_NEAR((models::surface_point_m(g, {-10, 400}) - g.nodes_m[3 * 5]).norm(), 0, 1e-12);
  EXPECT_THROW(models::surface_point_m(SurfaceGrid{}, {0, 0}), std::invalid_argument);
}

TEST(SurfacePose, FollowsTheSurface) {
  const auto& layout = testing::standard_layout();
  SurfaceGrid g = models::make_paper_grid(layout.spec(), 21, 25);
  // A cylinder about world y (radius 0.2 m) over paper x.
  const double radius = 0.2;
  for (std::size_t i = 0; i < g.nodes_m.size(); ++i) {
    const double a = g.paper_mm[i].x() * 1e-3 / radius;
    g.nodes_m[i] = {radius * std::sin(a), g.paper_mm[i].y() * 1e-3, radius * (1 - std::cos(a))};
  }
  const Eigen::Vector2d p(105.0, 148.5);
  const models::Pose3 pose = models::surface_pose(g, p);
  const double a = 0.105 / radius;
  EXPECT_NEAR((pose.linear().col(0) - Eigen::Vector3d(std::cos(a), 0, std::sin(a))).norm(), 0,
              2e-3);
  EXPECT_NEAR(pose.linear().determinant(), 1.0, 1e-9);
  EXPECT_NEAR(pose.translation().z(), radius * (1 - std::cos(a)), 2e-4);  // bilinear chord sag
  // At the paper's corner the stencil is clamped, the frame still a rotation.
  EXPECT_NEAR(models::surface_pose(g, {0, 0}).linear().determinant(), 1.0, 1e-9);
}

TEST(MakeModel, EveryKindByName) {
  const auto& layout = testing::standard_layout();
  for (const char* name : {"softmax", "physics", "isometric"}) {
    const auto kind = models::model_kind_from_name(name);
    ASSERT_TRUE(kind.has_value()) << name;
    EXPECT_EQ(models::to_string(*kind), name);
    const auto model = models::make_model(*kind, layout);
    ASSERT_NE(model, nullptr);
    EXPECT_EQ(model->kind(), *kind);
    EXPECT_FALSE(model->state().initialised);
    EXPECT_EQ(model->state().markers.size(), layout.markers().size());
  }
  EXPECT_FALSE(models::model_kind_from_name("Physics").has_value());
  EXPECT_FALSE(models::model_kind_from_name("").has_value());
  EXPECT_EQ(
      models::model_kinds_from_names({"isometric", "softmax"}),
      (std::vector<models::ModelKind>{models::ModelKind::kIsometric, models::ModelKind::kSoftMax}));
  EXPECT_THROW(models::model_kinds_from_names({"physics", "fem"}), std::invalid_argument);
  models::ModelOptions bad;
  bad.softmax.sigma_mm = 0;
  EXPECT_THROW(models::make_model(models::ModelKind::kSoftMax, layout, bad), std::invalid_argument);
  bad.physics.gain_dt = 1.5;
  EXPECT_THROW(models::make_model(models::ModelKind::kPhysics, layout, bad), std::invalid_argument);
}

}  // namespace
}  // namespace papertrack

namespace papertrack {
namespace {

// A flat state of the standard sheet with these markers seen.
models::PaperState state_with_seen(const std::vector<int>& seen_ids) {
  const auto& layout = testing::standard_layout();
  models::PaperState s;
  const Eigen::Vector2i size = models::grid_size_for(layout);
  s.surface = models::make_paper_grid(layout.spec(), size.x(), size.y());
  for (const auto& m : layout.markers()) {
    models::MarkerState ms;
    ms.id = m.id;
    ms.seen = std::find(seen_ids.begin(), seen_ids.end(), m.id) != seen_ids.end();
    s.markers.push_back(ms);
  }
  return s;
}

TEST(NodeConfidence, DataNearSeenMarkersInterpolatedBetweenExtrapolatedBeyond) {
  const auto& layout = testing::standard_layout();
  // The four corner markers of the 5 x 6 sheet seen: their cells are data, the middle of the
  // sheet lies between them, and nothing lies beyond them but the margins.
  std::vector<int> corners;
  for (const auto& m : layout.markers())
    if ((m.col == 0 || m.col == 4) && (m.row == 0 || m.row == 5)) corners.push_back(m.id);
  ASSERT_EQ(corners.size(), 4u);
  const auto state = state_with_seen(corners);
  const auto c = models::node_confidence(state, layout);
  ASSERT_EQ(c.size(), state.surface.paper_mm.size());
  const auto at = [&](double x, double y) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < c.size(); ++i)
      if ((state.surface.paper_mm[i] - Eigen::Vector2d(x, y)).norm() <
          (state.surface.paper_mm[best] - Eigen::Vector2d(x, y)).norm())
        best = i;
    return c[best];
  };
  const auto* corner = layout.find(corners.front());
  const auto near = at(corner->center_mm.x, corner->center_mm.y);
  EXPECT_EQ(near.support, models::NodeSupport::kData);
  EXPECT_NEAR(near.uncertainty_mm, models::NodeConfidenceOptions{}.data_floor_mm, 0.2);
  const auto middle = at(105.0, 148.5);
  EXPECT_EQ(middle.support, models::NodeSupport::kInterpolated);
  EXPECT_GT(middle.uncertainty_mm, near.uncertainty_mm);
  EXPECT_EQ(at(0.0, 0.0).support, models::NodeSupport::kExtrapolated);
  // One marker seen: everything but its cell is extrapolated, more uncertain the farther it is.
  const auto one = models::node_confidence(state_with_seen({corners.front()}), layout);
  EXPECT_EQ(one.back().support, models::NodeSupport::kExtrapolated);
  EXPECT_GT(one.back().uncertainty_mm, 50.0);
  // None seen: nothing to go by.
  for (const auto& n : models::node_confidence(state_with_seen({}), layout)) {
    EXPECT_EQ(n.support, models::NodeSupport::kExtrapolated);
    EXPECT_TRUE(std::isinf(n.uncertainty_mm));
  }
}

}  // namespace
}  // namespace papertrack
