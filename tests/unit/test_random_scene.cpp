// sim::random_scene: seeded, exactly isometric, on the table and in the workspace, every bend kind
// drawn, both faces up.

#include <gtest/gtest.h>

#include <set>

#include "papertrack/sim/random_scene.hpp"
#include "papertrack/sim/sheet_shapes.hpp"

namespace papertrack::sim {
namespace {

TEST(RandomScene, SameSeedSameSceneOtherSeedOtherScene) {
  const RandomScene a = random_scene(7), b = random_scene(7), c = random_scene(8);
  ASSERT_EQ(a.sheet.nodes_m.size(), b.sheet.nodes_m.size());
  for (std::size_t i = 0; i < a.sheet.nodes_m.size(); ++i)
    EXPECT_EQ(a.sheet.nodes_m[i], b.sheet.nodes_m[i]);
  EXPECT_EQ(a.description(), b.description());
  EXPECT_NE(a.description(), c.description());
}

TEST(RandomScene, IsometricRestingOnTheTableInsideTheWorkspace) {
  const RandomSceneOptions options;
  std::set<RandomBend> bends;
  std::set<markers::Face> faces;
  for (std::uint32_t seed = 1; seed <= 80; ++seed) {
    const RandomScene s = random_scene(seed, options);
    bends.insert(s.bend);
    faces.insert(s.face_up);
    // Chords of arcs shorten by s^2 / (24 R^2): 4 mm nodes on a 10 mm fold, well under 1 %.
    EXPECT_LE(max_edge_strain(s.sheet), 0.01) << s.description();
    EXPECT_NEAR(lowest_z_m(s.sheet), kSheetRestHeight_m, 1e-9) << s.description();
    for (const Eigen::Vector3d& p : s.sheet.nodes_m) {
      EXPECT_GE(p.x(), options.workspace.x_min_m - 1e-9) << s.description();
      EXPECT_LE(p.x(), options.workspace.x_max_m + 1e-9) << s.description();
      EXPECT_GE(p.y(), options.workspace.y_min_m - 1e-9) << s.description();
      EXPECT_LE(p.y(), options.workspace.y_max_m + 1e-9) << s.description();
    }
    if (s.bend != RandomBend::kFlat && s.bend != RandomBend::kFold &&
        s.bend != RandomBend::kCornerFold) {
      EXPECT_GE(s.radius_mm, options.min_radius_mm) << s.description();
    }
  }
  EXPECT_EQ(bends.size(), 8u);
  EXPECT_EQ(faces.size(), 2u);
}

TEST(RandomScene, BadOptionsAreRefused) {
  RandomSceneOptions o;
  o.min_radius_mm = 400;
  EXPECT_THROW(random_scene(1, o), std::invalid_argument);
  o = {};
  o.node_spacing_mm = 0;
  EXPECT_THROW(random_scene(1, o), std::invalid_argument);
  o = {};
  o.workspace = {0.1, 0.0, 0.0, 0.1};
  EXPECT_THROW(random_scene(1, o), std::invalid_argument);
}

}  // namespace
}  // namespace papertrack::sim
