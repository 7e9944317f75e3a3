// stats/percentile.hpp: linear interpolation between closest ranks, against its definition on
// sorted data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "papertrack/stats/percentile.hpp"

namespace papertrack::stats {
namespace {

TEST(Percentile, EndsAreTheMinimumAndTheMaximum) {
  const std::vector<double> v = {4, -1, 9, 2.5, 7};
  EXPECT_EQ(percentile(v, 0.0), -1.0);
  EXPECT_EQ(percentile(v, 1.0), 9.0);
}

TEST(Percentile, MedianIsTheMiddleValueOrTheMeanOfTheTwoMiddleValues) {
  EXPECT_EQ(median({5, 1, 3}), 3.0);
  EXPECT_EQ(median({8, 1, 3, 6}), 4.5);  // (3 + 6) / 2
  EXPECT_EQ(median({2}), 2.0);
}

TEST(Percentile, InterpolatesLinearlyBetweenRanks) {
  // Sorted: 10 20 30 40 50; p = 0.9 sits at rank 3.6, p = 0.3 at rank 1.2.
  const std::vector<double> v = {50, 10, 40, 20, 30};
  EXPECT_NEAR(percentile(v, 0.9), 46.0, 1e-12);
  EXPECT_NEAR(percentile(v, 0.3), 22.0, 1e-12);
  EXPECT_NEAR(percentile(v, 0.25), 20.0, 1e-12);  // exactly on rank 1
}

TEST(Percentile, AgreesWithTheDefinitionOnSortedRandomData) {
  std::mt19937 rng(11);
  std::lognormal_distribution<double> value(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> v(1 + rng() % 300);
    for (double& x : v)
      x = value(rng);
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    for (double p : {0.0, 0.01, 0.5, 0.9, 0.99, 1.0}) {
      const double h = p * static_cast<double>(sorted.size() - 1);
      const auto lo = static_cast<std::size_t>(std::floor(h));
      const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
      const double expected = sorted[lo] + (h - std::floor(h)) * (sorted[hi] - sorted[lo]);
      EXPECT_NEAR(percentile(v, p), expected, 1e-12 * (1 + std::abs(expected)))
          << "n " << v.size() << ", p " << p;
    }
  }
}

TEST(Percentile, RepeatedAndInfiniteValues) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(percentile({3, 3, 3, 3}, 0.37), 3.0);
  // The median of an odd count is the middle value even beside an infinite one.
  EXPECT_EQ(median({1, 2, inf}), 2.0);
  EXPECT_EQ(percentile({1, 2, inf}, 1.0), inf);
}

TEST(Percentile, NothingMeasuredIsZeroAndBadInputThrows) {
  EXPECT_EQ(percentile({}, 0.5), 0.0);
  EXPECT_EQ(median({}), 0.0);
  EXPECT_THROW(percentile({1, 2}, -0.1), std::invalid_argument);
  EXPECT_THROW(percentile({1, 2}, 1.5), std::invalid_argument);
  EXPECT_THROW(percentile({1, 2}, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(median({1, std::numeric_limits<double>::quiet_NaN(), 3}), std::invalid_argument);
}

}  // namespace
}  // namespace papertrack::stats
