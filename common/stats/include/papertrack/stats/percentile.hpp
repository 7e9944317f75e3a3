#pragma once
// Percentiles of measured figures (latencies, stage times, marker sizes), defined once so that
// every report of the project means the same thing by "median" or "p99".

#include <vector>

namespace papertrack::stats {

/// The p-quantile of `values` (0 <= p <= 1) by linear interpolation between closest ranks: with
/// the values sorted ascending, v[0] <= ... <= v[n-1], and h = p (n - 1),
///   percentile = v[floor h] (1 - f) + v[floor h + 1] f,  f = h - floor h
/// (v[floor h] itself when f = 0). This is NumPy's default ("linear"), R's type 7 and
/// PERCENTILE.INC: p = 0 gives the minimum, p = 1 the maximum, p = 0.5 the median (the mean of
/// the two middle values when n is even). 0 when `values` is empty (nothing measured). Takes the
/// values by value (it reorders them; O(n)). Throws std::invalid_argument when p is not in
/// [0, 1] or a value is NaN.
double percentile(std::vector<double> values, double p);

/// The median: percentile(values, 0.5).
double median(std::vector<double> values);

}  // namespace papertrack::stats
