// SheetMesh: bilinear points and front normals.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "papertrack/sim/recent_world.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::sim {
namespace {

// A flat sheet front-up on the table: paper x along world x, paper y along world -y (so paper
// z = x cross y points down, into the table, out of the back face).
SheetMesh flat_front_up(int cols, int rows) {
  SheetMesh mesh;
  mesh.cols = cols;
  mesh.rows = rows;
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      const double x_mm = i * mesh.width_mm / (cols - 1);
      const double y_mm = j * mesh.height_mm / (rows - 1);
      mesh.nodes_m.emplace_back(0.001 * x_mm, -0.001 * y_mm, 0.0);
    }
  }
  return mesh;
}

TEST(SheetMesh, PointIsBilinearAndClamped) {
  SheetMesh mesh = flat_front_up(3, 4);
  // Bend one node up: the centre of a cell then rises by a quarter of it.
  mesh.nodes_m[1 * 3 + 1].z() = 0.04;
  const double cell_x = 105.0, cell_y = 99.0;
  const Eigen::Vector3d mid = mesh.point_m(0.5 * cell_x, 0.5 * cell_y);
  EXPECT_NEAR(mid.x(), 0.001 * 0.5 * cell_x, 1e-12);
  EXPECT_NEAR(mid.y(), -0.001 * 0.5 * cell_y, 1e-12);
  EXPECT_NEAR(mid.z(), 0.01, 1e-12);
  EXPECT_TRUE(mesh.point_m(cell_x, cell_y).isApprox(mesh.node(1, 1)));
  EXPECT_TRUE(mesh.point_m(-5, 400).isApprox(mesh.node(0, 3)));
  EXPECT_TRUE(mesh.point_m(210, 297).isApprox(mesh.node(2, 3)));
}

TEST(SheetMesh, FrontNormalOfFlatSheetFrontUpIsUp) {
  const SheetMesh mesh = flat_front_up(5, 7);
  for (double x : {0.0, 30.0, 105.0, 210.0}) {
    for (double y : {0.0, 50.0, 297.0}) {
      EXPECT_TRUE(mesh.front_normal(x, y).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
    }
  }
}

TEST(SheetMesh, FrontNormalFlipsWithTheSheet) {
  SheetMesh mesh = flat_front_up(4, 4);
  for (auto& p : mesh.nodes_m)
    p.y() = -p.y();  // mirror: back face now up
  EXPECT_TRUE(mesh.front_normal(70, 80).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
}

TEST(SheetMesh, FrontNormalOfTiltedPatchIsPerpendicular) {
  SheetMesh mesh = flat_front_up(2, 2);
  // Tilt about world x by 30 degrees: y -> (y cos, y sin).
  const double a = M_PI / 6;
  for (auto& p : mesh.nodes_m)
    p = Eigen::Vector3d(p.x(), p.y() * std::cos(a), -p.y() * std::sin(a));
  const Eigen::Vector3d n = mesh.front_normal(100, 100);
  EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  EXPECT_NEAR(n.dot(mesh.node(1, 0) - mesh.node(0, 0)), 0.0, 1e-12);
  EXPECT_NEAR(n.dot(mesh.node(0, 1) - mesh.node(0, 0)), 0.0, 1e-12);
  EXPECT_GT(n.z(), 0.8);
}

TEST(SheetMesh, MalformedMeshThrows) {
  SheetMesh mesh = flat_front_up(3, 3);
  mesh.nodes_m.pop_back();
  EXPECT_THROW(mesh.point_m(1, 1), std::invalid_argument);
  SheetMesh empty;
  EXPECT_THROW(empty.front_normal(1, 1), std::invalid_argument);
}

// A live feed's motion (issue 15): the world between and just beyond its last two states.
TEST(RecentWorld, MovesNodesAndHandsAtTheVelocityOfTheLastTwoStates) {
  RecentWorld recent;
  EXPECT_FALSE(recent.at(0.0).has_value());
  WorldState a;
  a.time_s = 1.0;
  a.sheet = flat_front_up(3, 4);
  a.hands.push_back({{{Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d(0, 0, 0.2), 0.01}}, 150.0});
  recent.push(a);
  EXPECT_FALSE(recent.has_motion());
  EXPECT_TRUE(recent.at(1.5)->sheet.nodes_m[5].isApprox(a.sheet.nodes_m[5]));  // still: as it is
  WorldState b = a;
  b.time_s = 1.02;
  for (auto& p : b.sheet.nodes_m)
    p.x() += 0.004;  // 0.2 m/s along x
  b.hands[0].parts[0].b_m.z() += 0.002;
  recent.push(b);
  ASSERT_TRUE(recent.has_motion());
  const WorldState mid = *recent.at(1.01);
  EXPECT_DOUBLE_EQ(mid.time_s, 1.01);
  EXPECT_NEAR(mid.sheet.nodes_m[7].x() - a.sheet.nodes_m[7].x(), 0.002, 1e-12);
  const WorldState ahead = *recent.at(1.025);  // beyond the newest: extrapolated
  EXPECT_NEAR(ahead.sheet.nodes_m[0].x() - b.sheet.nodes_m[0].x(), 0.001, 1e-12);
  EXPECT_NEAR(ahead.hands[0].parts[0].b_m.z(), 0.2025, 1e-12);
  EXPECT_NEAR(ahead.hands[0].parts[0].a_m.z(), 0.1, 1e-12);
  // A feed that did not advance replaces the newest and keeps the velocity's other end.
  WorldState again = b;
  recent.push(again);
  EXPECT_TRUE(recent.has_motion());
  // A mesh of another size: no velocity, the newest as it is.
  WorldState other;
  other.time_s = 1.04;
  other.sheet = flat_front_up(4, 4);
  recent.push(other);
  EXPECT_FALSE(recent.has_motion());
  EXPECT_EQ(recent.at(1.05)->sheet.nodes_m.size(), 16u);
}

}  // namespace
}  // namespace papertrack::sim
