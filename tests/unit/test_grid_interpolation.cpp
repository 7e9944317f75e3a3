// geometry/grid_interpolation.hpp: cell lookup, stencils and bilinear interpolation on a regular
// grid, with its border rules.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "papertrack/geometry/grid_interpolation.hpp"

namespace papertrack::geometry {
namespace {

// 4 x 3 nodes over [10, 70] x [-5, 35] mm: cells of 20 mm x 20 mm.
RegularGrid offset_grid() {
  return {4, 3, Eigen::Vector2d(10, -5), Eigen::Vector2d(60, 40)};
}

Eigen::Vector2d node_point(const RegularGrid& g, int c, int r) {
  return g.origin_mm +
         Eigen::Vector2d(c * g.extent_mm.x() / (g.cols - 1), r * g.extent_mm.y() / (g.rows - 1));
}

// A function that is bilinear in x and y (so bilinear interpolation reproduces it exactly).
Eigen::Vector3d bilinear_field(const Eigen::Vector2d& p) {
  return {1.0 + 0.5 * p.x() - 0.25 * p.y(), -2.0 + 0.01 * p.x() * p.y(), 3.0 * p.y()};
}

std::vector<Eigen::Vector3d> sample(const RegularGrid& g,
                                    Eigen::Vector3d (*f)(const Eigen::Vector2d&)) {
  std::vector<Eigen::Vector3d> nodes;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      nodes.push_back(f(node_point(g, c, r)));
  return nodes;
}

::testing::AssertionResult is_cell(const GridCell& c, int col, int row, double u, double v) {
  if (c.col == col && c.row == row && std::abs(c.u - u) < 1e-12 && std::abs(c.v - v) < 1e-12)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "cell (" << c.col << ", " << c.row << ") at u " << c.u << ", v " << c.v;
}

TEST(GridInterpolation, LocatesCellsFromTheOrigin) {
  // 25 mm right of and 15 mm below the origin.
  EXPECT_TRUE(is_cell(locate_cell(offset_grid(), {35, 10}), 1, 0, 0.25, 0.75));
}

TEST(GridInterpolation, BoundariesBelongToTheNextCellButTheLastEdgesToTheLastCell) {
  const RegularGrid g = offset_grid();
  EXPECT_TRUE(is_cell(locate_cell(g, {30, 15}), 1, 1, 0.0, 0.0));  // on node (1, 1)
  EXPECT_TRUE(is_cell(locate_cell(g, {70, 35}), 2, 1, 1.0, 1.0));  // the far corner
  EXPECT_TRUE(is_cell(locate_cell(g, {70, 15}), 2, 1, 1.0, 0.0));  // last column, on row 1
}

TEST(GridInterpolation, PointsOutsideAreClampedToTheRectangle) {
  const RegularGrid g = offset_grid();
  EXPECT_TRUE(is_cell(locate_cell(g, {-100, -100}), 0, 0, 0.0, 0.0));
  const std::vector<Eigen::Vector3d> nodes = sample(g, bilinear_field);
  // Beyond one edge only that coordinate is clamped.
  EXPECT_TRUE(interpolate_bilinear(g, nodes, {500, 20})
                  .isApprox(interpolate_bilinear(g, nodes, {70, 20}), 1e-14));
  EXPECT_TRUE(interpolate_bilinear(g, nodes, {40, -9})
                  .isApprox(interpolate_bilinear(g, nodes, {40, -5}), 1e-14));
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(interpolate_bilinear(g, nodes, {inf, -inf}).isApprox(nodes[g.index(3, 0)], 1e-14));
}

TEST(GridInterpolation, StencilNamesTheCellsNodesWithWeightsSummingToOne) {
  const RegularGrid g = offset_grid();
  const BilinearStencil s = bilinear_stencil(g, {55, 25});  // cell (2, 1), u = 0.25, v = 0.5
  EXPECT_EQ(s.node[0], g.index(2, 1));
  EXPECT_EQ(s.node[1], g.index(3, 1));
  EXPECT_EQ(s.node[2], g.index(2, 2));
  EXPECT_EQ(s.node[3], g.index(3, 2));
  EXPECT_NEAR(s.weight[0], 0.75 * 0.5, 1e-12);
  EXPECT_NEAR(s.weight[1], 0.25 * 0.5, 1e-12);
  EXPECT_NEAR(s.weight[2], 0.75 * 0.5, 1e-12);
  EXPECT_NEAR(s.weight[3], 0.25 * 0.5, 1e-12);
}

TEST(GridInterpolation, ReproducesABilinearFieldAndPassesThroughTheNodes) {
  const RegularGrid g = offset_grid();
  const std::vector<Eigen::Vector3d> nodes = sample(g, bilinear_field);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(10, 70), y(-5, 35);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector2d p(x(rng), y(rng));
    EXPECT_LT((interpolate_bilinear(g, nodes, p) - bilinear_field(p)).norm(), 1e-12);
    const BilinearStencil s = bilinear_stencil(g, p);
    EXPECT_NEAR(s.weight[0] + s.weight[1] + s.weight[2] + s.weight[3], 1.0, 1e-15);
    for (double w : s.weight)
      EXPECT_GE(w, 0.0);
  }
  // Arbitrary node values: the surface passes through every node, and a cell's centre is the
  // mean of its corners.
  std::vector<Eigen::Vector3d> bumpy(nodes.size());
  for (auto& n : bumpy)
    n = Eigen::Vector3d(x(rng), y(rng), x(rng));
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      EXPECT_TRUE(interpolate_bilinear(g, bumpy, node_point(g, c, r))
                      .isApprox(bumpy[g.index(c, r)], 1e-12));
  const Eigen::Vector3d mean = 0.25 * (bumpy[g.index(1, 0)] + bumpy[g.index(2, 0)] +
                                       bumpy[g.index(1, 1)] + bumpy[g.index(2, 1)]);
  EXPECT_TRUE(interpolate_bilinear(g, bumpy, {40, 5}).isApprox(mean, 1e-12));
}

TEST(GridInterpolation, MalformedGridsAndNaNThrow) {
  const RegularGrid g = offset_grid();
  const std::vector<Eigen::Vector3d> nodes = sample(g, bilinear_field);
  RegularGrid one_column = g;
  one_column.cols = 1;
  EXPECT_THROW(locate_cell(one_column, {20, 20}), std::invalid_argument);
  RegularGrid flat = g;
  flat.extent_mm.y() = 0;
  EXPECT_THROW(bilinear_stencil(flat, {20, 20}), std::invalid_argument);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(locate_cell(g, {nan, 20}), std::invalid_argument);
  EXPECT_THROW(locate_cell(g, {20, nan}), std::invalid_argument);
  const std::vector<Eigen::Vector3d> short_nodes(nodes.begin(), nodes.end() - 1);
  EXPECT_THROW(interpolate_bilinear(g, short_nodes, {20, 20}), std::invalid_argument);
}

}  // namespace
}  // namespace papertrack::geometry
