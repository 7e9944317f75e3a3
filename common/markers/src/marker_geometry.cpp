#include "papertrack/markers/marker_geometry.hpp"

#include <stdexcept>

namespace papertrack::markers {

double dot_left_units(int dot_count, int index) {
  static constexpr std::array<std::array<double, 5>, 6> kLeft = {{
      {},
      {6},
      {2, 10},
      {2, 6, 10},
      {2, 4, 8, 10},
      {2, 4, 6, 8, 10},
  }};
  if (dot_count < 1 || dot_count > kMaxDotsPerBar || index < 0 || index >= dot_count)
    throw std::out_of_range("dot_left_units: no dot " + std::to_string(index) + " in a bar of " +
                            std::to_string(dot_count));
  return kLeft[dot_count][index];
}

std::vector<DotPlacement> dot_placements(const MarkerCode& code) {
  std::vector<DotPlacement> dots;
  dots.reserve(code.total_dots());
  for (int bar = 0; bar < kBarCount; ++bar)
    for (int j = 0; j < code.counts[bar]; ++j)
      dots.push_back({bar, j, dot_center_units(bar, code.counts[bar], j)});
  return dots;
}

}  // namespace papertrack::markers
