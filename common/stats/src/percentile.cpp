#include "papertrack/stats/percentile.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace papertrack::stats {

double percentile(std::vector<double> values, double p) {
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("percentile: p must be in [0, 1]");
  // NaN breaks the ordering the selection relies on.
  if (std::any_of(values.begin(), values.end(), [](double x) { return std::isnan(x); }))
    throw std::invalid_argument("percentile: a value is NaN");
  if (values.empty()) return 0.0;
  const double h = p * static_cast<double>(values.size() - 1);
  const auto i = static_cast<std::size_t>(h);
  const double f = h - static_cast<double>(i);
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(i);
  std::nth_element(values.begin(), at, values.end());
  if (f == 0.0) return *at;  // also keeps an infinite neighbour out (inf * 0 is NaN)
  // After nth_element everything behind `at` is >= it: the next rank is their minimum.
  const double next = *std::min_element(at + 1, values.end());
  return *at * (1 - f) + next * f;
}

double median(std::vector<double> values) {
  return percentile(std::move(values), 0.5);
}

}  // namespace papertrack::stats
