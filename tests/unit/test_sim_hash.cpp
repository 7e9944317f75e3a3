// sim/hash.hpp: the integer mixer behind the simulator's deterministic noise and jitter.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cstdint>
#include <random>
#include <unordered_set>

#include "papertrack/sim/hash.hpp"

namespace papertrack::sim::detail {
namespace {

TEST(Mix32, IsABijectionOnConsecutiveInputs) {
  // Consecutive inputs are how the renderer calls it (pixel indices): no two may collide.
  std::unordered_set<std::uint32_t> seen;
  for (std::uint32_t x = 0; x < (1u << 18); ++x)
    EXPECT_TRUE(seen.insert(mix32(x)).second) << "collision at " << x;
  EXPECT_EQ(mix32(0), 0u);
}

TEST(Mix32, EveryInputBitFlipsAboutHalfTheOutputBits) {
  std::mt19937 rng(3);
  const int trials = 4000;
  for (int bit = 0; bit < 32; ++bit) {
    double flipped = 0;
    for (int t = 0; t < trials; ++t) {
      const auto x = static_cast<std::uint32_t>(rng());
      flipped += std::popcount(mix32(x) ^ mix32(x ^ (1u << bit)));
    }
    EXPECT_NEAR(flipped / trials, 16.0, 0.5) << "input bit " << bit;
  }
}

TEST(Mix32, NeighbouringInputsGiveUnrelatedLowBits) {
  // The sensor noise reads bytes of the hash of consecutive pixel indices: their low bytes must
  // be spread evenly (each of 256 values about equally often).
  std::array<int, 256> counts{};
  const int n = 256 * 400;
  for (std::uint32_t x = 0; x < n; ++x)
    ++counts[mix32(x) & 0xFFu];
  for (int c : counts) {
    EXPECT_GT(c, 400 - 100);
    EXPECT_LT(c, 400 + 100);
  }
}

}  // namespace
}  // namespace papertrack::sim::detail
