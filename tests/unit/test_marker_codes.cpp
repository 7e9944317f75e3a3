// The marker code family of markers.md, "The 60 valid codes", and the dot geometry table.

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <stdexcept>
#include <vector>

#include "papertrack/markers/codes.hpp"
#include "papertrack/markers/marker_geometry.hpp"

namespace pm = papertrack::markers;

namespace {

// The 120 sorted candidates (counts 0..5, not all equal), in lexicographic order, built here
// independently of the library.
std::vector<pm::MarkerCode> candidates() {
  std::vector<pm::MarkerCode> all;
  for (int a = 0; a <= 5; ++a)
    for (int b = a; b <= 5; ++b)
      for (int c = b; c <= 5; ++c)
        for (int d = c; d <= 5; ++d)
          if (a != d) all.push_back({{a, b, c, d}});
  return all;
}

int l1(const pm::MarkerCode& x, const pm::MarkerCode& y) {
  int d = 0;
  for (int i = 0; i < 4; ++i)
    d += std::abs(x.counts[i] - y.counts[i]);
  return d;
}

std::set<int> ids(std::span<const pm::MarkerCode> codes) {
  std::set<int> s;
  for (const auto& c : codes)
    s.insert(pm::marker_id(c));
  return s;
}

}  // namespace

TEST(MarkerCodes, ThereAreExactly120CandidatesAnd60Codes) {
  EXPECT_EQ(candidates().size(), 120u);
  EXPECT_EQ(pm::valid_codes().size(), 60u);
  EXPECT_EQ(pm::kValidCodeCount, 60);
  EXPECT_EQ(ids(pm::valid_codes()).size(), 60u) << "ids must be distinct";
}

TEST(MarkerCodes, AllPairwiseDistancesAreAtLeastTwo) {
  const auto codes = pm::valid_codes();
  int min_distance = 100;
  for (std::size_t i = 0; i < codes.size(); ++i)
    for (std::size_t j = i + 1; j < codes.size(); ++j) {
      EXPECT_EQ(pm::code_distance(codes[i], codes[j]), l1(codes[i], codes[j]));
      min_distance = std::min(min_distance, l1(codes[i], codes[j]));
    }
  EXPECT_EQ(min_distance, 2);
}

TEST(MarkerCodes, AllCodesAreSortedInRangeNotAllEqualWithOddSum) {
  for (const auto& c : pm::valid_codes()) {
    EXPECT_TRUE(std::is_sorted(c.counts.begin(), c.counts.end())) << pm::to_string(c);
    EXPECT_GE(c.counts[0], 0);
    EXPECT_LE(c.counts[3], 5);
    EXPECT_LT(c.counts[0], c.counts[3]) << pm::to_string(c);
    EXPECT_EQ(c.total_dots() % 2, 1) << pm::to_string(c);
    EXPECT_TRUE(pm::is_valid_code(c));
  }
  const auto by_id = pm::valid_codes();
  EXPECT_TRUE(std::is_sorted(by_id.begin(), by_id.end(), [](const auto& a, const auto& b) {
    return pm::marker_id(a) < pm::marker_id(b);
  }));
}

TEST(MarkerCodes, GreedyConstructionEqualsOddSumRule) {
  // The paper's construction, redone here: walk the candidates lexicographically and keep each at
  // distance >= 2 from all kept ones.
  std::vector<pm::MarkerCode> greedy;
  for (const auto& c : candidates())
    if (std::all_of(greedy.begin(), greedy.end(), [&](const auto& k) { return l1(k, c) >= 2; }))
      greedy.push_back(c);
  std::vector<pm::MarkerCode> odd;
  for (const auto& c : candidates())
    if (c.total_dots() % 2 == 1) odd.push_back(c);
  EXPECT_EQ(greedy.size(), 60u);
  EXPECT_EQ(ids(greedy), ids(odd));
  EXPECT_EQ(ids(pm::valid_codes()), ids(odd));
  // And is_valid_code draws the same line over all 1296 ids.
  int valid = 0;
  for (int id = 0; id < 1296; ++id) {
    const bool expected = ids(odd).count(id) == 1;
    EXPECT_EQ(pm::is_valid_code(pm::code_of_id(id)), expected) << id;
    valid += expected;
  }
  EXPECT_EQ(valid, 60);
}

TEST(MarkerCodes, OneDotMoreOrLessNeverGivesAnotherCode) {
  for (const auto& c : pm::valid_codes())
    for (int bar = 0; bar < 4; ++bar)
      for (const int delta : {-1, 1}) {
        auto counts = c.counts;
        counts[bar] += delta;
        if (counts[bar] < 0 || counts[bar] > 5) continue;
        EXPECT_FALSE(pm::id_from_dot_counts(counts).has_value()) << pm::to_string(c);
      }
}

TEST(MarkerCodes, IdFormulaAndExamples) {
  EXPECT_EQ(pm::marker_id({{0, 0, 0, 1}}), 216);
  EXPECT_EQ(pm::marker_id({{1, 1, 2, 3}}), 727);
  EXPECT_EQ(pm::marker_id({{0, 5, 5, 5}}), 1290);
  for (const auto& c : pm::valid_codes()) {
    const auto& n = c.counts;
    EXPECT_EQ(pm::marker_id(c), n[0] + 6 * n[1] + 36 * n[2] + 216 * n[3]);
    EXPECT_EQ(pm::code_of_id(pm::marker_id(c)), c);
  }
  EXPECT_EQ(pm::marker_id(pm::valid_codes().front()), 216);
  EXPECT_LE(pm::marker_id(pm::valid_codes().back()), 1294);
  EXPECT_FALSE(pm::is_valid_code(pm::code_of_id(1295)));  // (5,5,5,5): all equal
  EXPECT_FALSE(pm::id_from_dot_counts({5, 5, 5, 5}).has_value());
}

TEST(MarkerCodes, IdFromUnsortedDotCounts) {
  EXPECT_EQ(pm::id_from_dot_counts({3, 1, 2, 1}), 727);
  EXPECT_EQ(pm::id_from_dot_counts({1, 0, 0, 0}), 216);
  EXPECT_EQ(pm::id_from_dot_counts({5, 0, 5, 5}), 1290);
  for (const auto& c : pm::valid_codes()) {
    auto counts = c.counts;
    std::reverse(counts.begin(), counts.end());
    EXPECT_EQ(pm::id_from_dot_counts(counts), pm::marker_id(c));
  }
}

TEST(MarkerCodes, InvalidCountsAreRejected) {
  EXPECT_FALSE(pm::id_from_dot_counts({0, 0, 1, 1}).has_value());   // even total
  EXPECT_FALSE(pm::id_from_dot_counts({1, 1, 1, 1}).has_value());   // all equal
  EXPECT_FALSE(pm::id_from_dot_counts({3, 3, 3, 3}).has_value());   // all equal
  EXPECT_FALSE(pm::id_from_dot_counts({0, 0, 0, 6}).has_value());   // 6 dots in a bar
  EXPECT_FALSE(pm::id_from_dot_counts({-1, 0, 1, 1}).has_value());  // negative
  EXPECT_FALSE(pm::id_from_dot_counts({0, 0, 0, 0}).has_value());
  EXPECT_FALSE(pm::is_valid_code({{1, 0, 0, 0}}));  // valid counts but not sorted
}

TEST(MarkerCodes, PreferenceOrderIsAPermutationWithFullBarsFirst) {
  const auto pref = pm::valid_codes_by_preference();
  ASSERT_EQ(pref.size(), 60u);
  EXPECT_EQ(ids(pref), ids(pm::valid_codes()));
  EXPECT_EQ(ids(pref).size(), 60u);
  // Codes where every bar has a dot come first, most dots first within each group.
  bool seen_empty_bar = false;
  for (std::size_t k = 0; k < pref.size(); ++k) {
    const bool full = pref[k].counts[0] > 0;
    if (!full) seen_empty_bar = true;
    EXPECT_FALSE(full && seen_empty_bar) << pm::to_string(pref[k]);
    if (k > 0 && (pref[k - 1].counts[0] > 0) == full) {
      EXPECT_GE(pref[k - 1].total_dots(), pref[k].total_dots());
    }
  }
}

TEST(MarkerGeometry, DotLeftUnitsTable) {
  const std::vector<std::vector<double>> table = {
      {6}, {2, 10}, {2, 6, 10}, {2, 4, 8, 10}, {2, 4, 6, 8, 10}};
  for (int n = 1; n <= 5; ++n)
    for (int j = 0; j < n; ++j) {
      EXPECT_DOUBLE_EQ(pm::dot_left_units(n, j), table[n - 1][j]) << n << " dots, dot " << j;
      const pm::Point2 c = pm::dot_center_units(2, n, j);
      EXPECT_DOUBLE_EQ(c.x, table[n - 1][j] + 0.5);
      EXPECT_DOUBLE_EQ(c.y, 4 * 2 + 2.5);
    }
  EXPECT_THROW(pm::dot_left_units(0, 0), std::out_of_range);
  EXPECT_THROW(pm::dot_left_units(6, 0), std::out_of_range);
  EXPECT_THROW(pm::dot_left_units(3, 3), std::out_of_range);
  EXPECT_THROW(pm::dot_left_units(3, -1), std::out_of_range);
}

TEST(MarkerGeometry, DotsLieInsideTheirBarsWithoutTouching) {
  for (const auto& c : pm::valid_codes()) {
    const auto dots = pm::dot_placements(c);
    EXPECT_EQ(static_cast<int>(dots.size()), c.total_dots());
    for (std::size_t k = 0; k < dots.size(); ++k) {
      const auto bar = pm::bar_rect_units(dots[k].bar);
      EXPECT_GE(dots[k].center_units.x - 0.5, bar.x0 + 1.0);  // a white margin around each dot
      EXPECT_LE(dots[k].center_units.x + 0.5, bar.x1 - 1.0);
      EXPECT_DOUBLE_EQ(dots[k].center_units.y, bar.center().y);
      if (k > 0 && dots[k - 1].bar == dots[k].bar) {
        EXPECT_GE(dots[k].center_units.x - dots[k - 1].center_units.x, 2.0);
      }
    }
  }
}
