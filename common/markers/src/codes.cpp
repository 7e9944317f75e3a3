#include "papertrack/markers/codes.hpp"

#include <algorithm>
#include <cstdlib>
#include <vector>

namespace papertrack::markers {
namespace {

// Walks the sorted candidates in lexicographic order and keeps each one at distance >= 2 from all
// kept ones: the paper's construction, kept literally so that the tests can check it yields the
// odd-total rule of markers.md.
std::vector<MarkerCode> build_family() {
  std::vector<MarkerCode> kept;
  for (int a = 0; a <= kMaxDotsPerBar; ++a)
    for (int b = a; b <= kMaxDotsPerBar; ++b)
      for (int c = b; c <= kMaxDotsPerBar; ++c)
        for (int d = c; d <= kMaxDotsPerBar; ++d) {
          if (a == d) continue;  // all four equal: rotation-ambiguous
          const MarkerCode candidate{{a, b, c, d}};
          const bool far = std::all_of(kept.begin(), kept.end(), [&](const MarkerCode& k) {
            return code_distance(k, candidate) >= 2;
          });
          if (far) kept.push_back(candidate);
        }
  std::sort(kept.begin(), kept.end(),
            [](const MarkerCode& x, const MarkerCode& y) { return marker_id(x) < marker_id(y); });
  return kept;
}

const std::vector<MarkerCode>& family() {
  static const std::vector<MarkerCode> codes = build_family();
  return codes;
}

}  // namespace

int marker_id(const MarkerCode& code) {
  return code.counts[0] + 6 * code.counts[1] + 36 * code.counts[2] + 216 * code.counts[3];
}

MarkerCode code_of_id(int id) {
  MarkerCode code;
  for (int i = 0; i < kBarCount; ++i) {
    code.counts[i] = id % 6;
    id /= 6;
  }
  return code;
}

bool is_valid_code(const MarkerCode& code) {
  const auto& n = code.counts;
  if (n[0] < 0 || n[3] > kMaxDotsPerBar) return false;
  if (!std::is_sorted(n.begin(), n.end())) return false;
  if (n[0] == n[3]) return false;
  return code.total_dots() % 2 == 1;
}

std::optional<int> id_from_dot_counts(std::array<int, kBarCount> dot_counts) {
  std::sort(dot_counts.begin(), dot_counts.end());
  const MarkerCode code{dot_counts};
  if (!is_valid_code(code)) return std::nullopt;
  return marker_id(code);
}

std::span<const MarkerCode> valid_codes() {
  return family();
}

std::span<const MarkerCode> valid_codes_by_preference() {
  static const std::vector<MarkerCode> ordered = [] {
    std::vector<MarkerCode> codes = family();
    std::stable_sort(codes.begin(), codes.end(), [](const MarkerCode& x, const MarkerCode& y) {
      const bool x_full = x.counts[0] > 0, y_full = y.counts[0] > 0;
      if (x_full != y_full) return x_full;
      if (x.total_dots() != y.total_dots()) return x.total_dots() > y.total_dots();
      return marker_id(x) < marker_id(y);
    });
    return codes;
  }();
  return ordered;
}

int code_distance(const MarkerCode& a, const MarkerCode& b) {
  int d = 0;
  for (int i = 0; i < kBarCount; ++i)
    d += std::abs(a.counts[i] - b.counts[i]);
  return d;
}

std::string to_string(const MarkerCode& code) {
  std::string s = "(";
  for (int i = 0; i < kBarCount; ++i) {
    if (i) s += ",";
    s += std::to_string(code.counts[i]);
  }
  return s + ")";
}

}  // namespace papertrack::markers
