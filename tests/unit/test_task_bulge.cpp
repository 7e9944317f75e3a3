// The bulge estimate (common/task/bulge_estimate.hpp) against sheets bent into known ridges.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "papertrack/task/bulge_estimate.hpp"
#include "papertrack/task/pickup_controller.hpp"
#include "support/paper_states.hpp"

namespace papertrack::task {
namespace {

using testing::SheetPlacement;

const markers::SheetLayout& layout() {
  static const markers::SheetLayout l = markers::SheetLayout::make({});
  return l;
}

struct RidgeCase {
  SheetPlacement placement;
  double centre_y_mm, width_mm, height_m;
};

// Ridges as the bulging hand makes them near the sheet's centre, anywhere on the table.
RidgeCase random_ridge(std::mt19937& rng, double min_width_mm, double max_width_mm) {
  std::uniform_real_distribution<double> x(0.25, 0.55), y(-0.2, 0.2), yaw(-M_PI, M_PI),
      centre(118.0, 178.0), width(min_width_mm, max_width_mm), height(0.02, 0.05);
  return {{{x(rng), y(rng)}, yaw(rng)}, centre(rng), width(rng), height(rng)};
}

// The worst grasp-point error (m) over `trials` random ridges, and the worst height error.
std::pair<double, double> worst_errors(BulgeSamples source, double min_width_mm,
                                       double max_width_mm, int trials, std::uint32_t seed) {
  std::mt19937 rng(seed);
  double worst_point = 0.0, worst_height = 0.0;
  for (int i = 0; i < trials; ++i) {
    const RidgeCase r = random_ridge(rng, min_width_mm, max_width_mm);
    const auto height = testing::raised_cosine_ridge(r.centre_y_mm, r.width_mm, r.height_m);
    const models::PaperState paper = testing::make_paper_state(r.placement, height, 1.0);
    const BulgeEstimate b =
        estimate_bulge(bulge_samples(paper, layout(), source), bulge_params(source, {}, false));
    EXPECT_TRUE(b.valid) << b.reason;
    if (!b.valid) continue;
    // The true ridge top on each long edge of the paper.
    for (int e = 0; e < 2; ++e) {
      const Eigen::Vector2d edge_top(e == 0 ? 0.0 : 210.0, r.centre_y_mm);
      const Eigen::Vector3d truth = testing::sheet_point_m(r.placement, {}, height, edge_top);
      worst_point = std::max(worst_point, (b.grasp_points_m[e] - truth).norm());
    }
    worst_height = std::max(worst_height, std::abs(b.bulge_height_m - r.height_m));
    // The ridge runs across the sheet: along paper x, which is world (-sin yaw, cos yaw).
    const Eigen::Vector3d across(-std::sin(r.placement.yaw_rad), std::cos(r.placement.yaw_rad), 0);
    EXPECT_GT(b.ridge_direction.dot(across), 0.999);
  }
  return {worst_point, worst_height};
}

TEST(BulgeEstimate, FlatSheetHasNoBulge) {
  const models::PaperState paper =
      testing::make_paper_state({{0.4, 0.1}, 0.7}, testing::flat_sheet(), 0.0);
  const BulgeEstimate b =
      estimate_bulge(bulge_samples(paper, layout(), BulgeSamples::kMarkerCentres));
  ASSERT_TRUE(b.valid) << b.reason;
  EXPECT_LT(b.bulge_height_m, 1e-6);
  EXPECT_EQ(b.edges[0].samples, 6);  // one marker column per long edge, 6 rows
  EXPECT_EQ(b.edges[1].samples, 6);
  EXPECT_EQ(b.edges[0].order, 4);
  EXPECT_LT(b.residual_rms_m, 1e-9);
}

// The paper's estimate, from the marker centres of the outer columns (6 per edge, 49.5 mm apart):
// a 4th-order polynomial follows a ridge that spans most of the sheet's length.
TEST(BulgeEstimate, MarkerCentresFindBroadRidgesWithin5mm) {
  const auto [point, height] = worst_errors(BulgeSamples::kMarkerCentres, 220.0, 297.0, 200, 1);
  EXPECT_LT(point, 0.005);
  EXPECT_LT(height, 0.005);
  RecordProperty("worst_grasp_error_mm", std::to_string(point * 1e3));
}

// Narrower ridges fall between the marker rows; the model's edge nodes (25 per edge) see them.
TEST(BulgeEstimate, EdgeNodesFindNarrowerRidgesWithin5mm) {
  const auto [point, height] = worst_errors(BulgeSamples::kEdgeNodes, 120.0, 297.0, 200, 2);
  EXPECT_LT(point, 0.005);
  EXPECT_LT(height, 0.005);
}

// The limit, measured: marker centres cannot place a 120 mm ridge within 5 mm (so the test above
// is not one that passes for any ridge).
TEST(BulgeEstimate, MarkerCentresMissNarrowRidges) {
  const auto [point, height] = worst_errors(BulgeSamples::kMarkerCentres, 120.0, 130.0, 100, 3);
  EXPECT_GT(point, 0.005);
  (void)height;
}

TEST(BulgeEstimate, TrustedOnlySkipsUnseenMarkers) {
  const SheetPlacement placement{{0.35, -0.05}, 0.3};
  const auto height = testing::raised_cosine_ridge(150.0, 260.0, 0.03);
  models::PaperState paper = testing::make_paper_state(placement, height, 0.0);
  // One edge marker the model got wrong, marked unseen: 4 cm too high.
  for (models::MarkerState& m : paper.markers) {
    const markers::PlacedMarker* placed = layout().find(m.id);
    if (placed->col == 0 && placed->row == 1) {
      m.seen = false;
      m.world_T_marker.translation().z() += 0.04;
    }
  }
  const auto samples = bulge_samples(paper, layout(), BulgeSamples::kMarkerCentres);
  BulgeParams all, trusted;
  trusted.trusted_only = true;
  const Eigen::Vector3d truth = testing::sheet_point_m(placement, {}, height, {0.0, 150.0});
  const BulgeEstimate with_all = estimate_bulge(samples, all);
  const BulgeEstimate with_trusted = estimate_bulge(samples, trusted);
  ASSERT_TRUE(with_all.valid && with_trusted.valid);
  EXPECT_EQ(with_trusted.edges[0].samples, 5);
  EXPECT_EQ(with_trusted.edges[0].order, 4);
  EXPECT_GT((with_all.grasp_points_m[0] - truth).norm(), 0.01);
  EXPECT_LT((with_trusted.grasp_points_m[0] - truth).norm(), 0.005);
}

TEST(BulgeEstimate, TooFewSamplesIsInvalidWithAReason) {
  const models::PaperState paper = testing::make_paper_state({}, testing::flat_sheet(), 0.0);
  std::vector<SheetSample> samples = bulge_samples(paper, layout(), BulgeSamples::kMarkerCentres);
  BulgeParams trusted;
  trusted.trusted_only = true;
  int unseen = 0;
  for (SheetSample& s : samples)
    if (s.paper_mm.x() < 50.0 && unseen < 4) s.trusted = false, ++unseen;
  const BulgeEstimate b = estimate_bulge(samples, trusted);
  EXPECT_FALSE(b.valid);
  EXPECT_NE(b.reason.find("2 samples, need 3"), std::string::npos) << b.reason;
  EXPECT_FALSE(estimate_bulge({}).valid);
  samples[0].world_m.x() = std::nan("");
  EXPECT_TRUE(estimate_bulge(samples).valid);  // the one non-finite sample is left out
  BulgeParams bad;
  bad.polynomial_order = 1;
  EXPECT_THROW(estimate_bulge(samples, bad), std::invalid_argument);
  bad = {};
  bad.edge_band_mm = 0.0;
  EXPECT_THROW(estimate_bulge(samples, bad), std::invalid_argument);
}

TEST(RidgeSpan, MeasuresTheRidgeAboveAHeightAcrossIt) {
  // A ridge along world y, 40 mm high with a raised-cosine cross-section 100 mm wide along x:
  // above 20 mm (half its height) it spans x in [-25, 25] mm.
  std::vector<SheetSample> samples;
  for (int i = -80; i <= 80; ++i)
    for (int j = -5; j <= 5; ++j) {
      const double x = 0.001 * i;
      const double z =
          std::abs(x) < 0.05 ? 0.02 * (1.0 + std::cos(std::numbers::pi * x / 0.05)) : 0.0;
      samples.push_back({{0.0, 0.0}, {0.3 + x, 0.1 + 0.004 * j, z}, true});
    }
  const Eigen::Vector3d centre(0.31, 0.1, 0.02);  // off the ridge's middle by 10 mm
  const RidgeSpan span = ridge_span(samples, centre, Eigen::Vector3d::UnitX(), 0.02, 0.008, 0.08);
  ASSERT_TRUE(span.valid);
  EXPECT_NEAR(span.low_m, -0.035, 0.0011);
  EXPECT_NEAR(span.high_m, 0.015, 0.0011);
  EXPECT_GT(span.samples, 100);
  // Across the other way the offsets change sign; above the ridge there is nothing.
  const RidgeSpan back = ridge_span(samples, centre, -Eigen::Vector3d::UnitX(), 0.02, 0.008, 0.08);
  EXPECT_NEAR(back.low_m, -span.high_m, 1e-9);
  EXPECT_FALSE(ridge_span(samples, centre, Eigen::Vector3d::UnitX(), 0.05, 0.008, 0.08).valid);
  // A band off the samples, or a vertical direction, finds nothing.
  EXPECT_EQ(ridge_span(samples, centre + Eigen::Vector3d(0, 0.2, 0), Eigen::Vector3d::UnitX(), 0.02,
                       0.008, 0.08)
                .samples,
            0);
  EXPECT_FALSE(ridge_span(samples, centre, Eigen::Vector3d::UnitZ(), 0.0, 0.008, 0.08).valid);
}

}  // namespace
}  // namespace papertrack::task
