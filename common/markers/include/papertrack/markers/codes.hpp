#pragma once
// The paper's marker code family (markers.md, "The 60 valid codes").
//
// A marker's code is the sorted list of the dot counts of its four bars. Of the 120 sorted
// candidates with counts in 0..5 and not all equal, the error-detecting subset keeps the 60 codes
// at pairwise L1 distance >= 2, which are exactly those with an odd number of dots: one missing or
// one extra dot always yields an invalid code.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

namespace papertrack::markers {

inline constexpr int kBarCount = 4;
inline constexpr int kMaxDotsPerBar = 5;
inline constexpr int kValidCodeCount = 60;
/// Ids of all codes, valid or not: 6^4 (four base-6 digits), so ids are 0..kIdCount - 1.
inline constexpr int kIdCount = 1296;

/// Dot counts of the four bars, sorted ascending (n0 <= n1 <= n2 <= n3). Bar i of a printed marker
/// (top to bottom) carries counts[i] dots.
struct MarkerCode {
  std::array<int, kBarCount> counts{};

  int total_dots() const { return counts[0] + counts[1] + counts[2] + counts[3]; }
  friend bool operator==(const MarkerCode&, const MarkerCode&) = default;
};

/// id = n0 + 6 n1 + 36 n2 + 216 n3 (base 6, n0 the lowest digit).
int marker_id(const MarkerCode& code);

/// The code of any (possibly invalid) id in 0..kIdCount - 1, as base-6 digits.
MarkerCode code_of_id(int id);

/// True for the 60 codes of the family: sorted, counts in 0..5, not all equal, odd dot total.
bool is_valid_code(const MarkerCode& code);

/// The id of the valid code with these (unsorted) bar dot counts, or nothing if it is not valid.
std::optional<int> id_from_dot_counts(std::array<int, kBarCount> dot_counts);

/// The 60 valid codes, in ascending id order.
std::span<const MarkerCode> valid_codes();

/// The valid codes in the order a sheet assigns them: first those where every bar carries a dot
/// (more points per marker and a geometry check on every bar), most dots first; then the rest.
std::span<const MarkerCode> valid_codes_by_preference();

/// L1 distance between codes.
int code_distance(const MarkerCode& a, const MarkerCode& b);

std::string to_string(const MarkerCode& code);

}  // namespace papertrack::markers
