#pragma once
// Random numbers for the world's scenarios that are the same on every platform: std::mt19937's
// output sequence is fixed by the standard, its distributions are not, so we map its words
// ourselves.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <string_view>

#include "papertrack/geometry/camera_rig.hpp"

namespace papertrack::sim::detail {

class WorldRandom {
 public:
  explicit WorldRandom(std::uint32_t seed) : engine_(seed) {}
  /// Seed mixed with a name (FNV-1a), so that scenarios with the same seed differ.
  WorldRandom(std::uint32_t seed, std::string_view name) : engine_(mix(seed, name)) {}

  /// Uniform in [0, 1).
  double unit() { return static_cast<double>(engine_()) / 4294967296.0; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
  /// Uniform integer in [0, n), n >= 1.
  int index(int n) { return static_cast<int>(unit() * n); }
  bool coin() { return (engine_() & 1u) != 0; }

  static std::uint32_t mix(std::uint32_t seed, std::string_view name) {
    std::uint32_t h = 2166136261u;
    for (char c : name) {
      h ^= static_cast<unsigned char>(c);
      h *= 16777619u;
    }
    return h ^ (seed * 2654435761u);
  }

 private:
  std::mt19937 engine_;
};

struct TablePose {
  double x_m = 0, y_m = 0, yaw_rad = 0;
};

// A random yaw and a centre for which the flat sheet lies inside the workspace. Bent sheets cover
// less of the table than flat ones (|c_across(s)| <= |s|), so they fit too.
inline TablePose random_table_pose(WorldRandom& rng, double w_mm, double h_mm,
                                   const geometry::Workspace& ws) {
  TablePose p;
  p.yaw_rad = rng.uniform(0.0, 2 * std::numbers::pi);
  const double c = std::abs(std::cos(p.yaw_rad)), s = std::abs(std::sin(p.yaw_rad));
  const double hx = 0.5e-3 * (w_mm * c + h_mm * s), hy = 0.5e-3 * (w_mm * s + h_mm * c);
  const double x_lo = ws.x_min_m + hx, x_hi = ws.x_max_m - hx;
  const double y_lo = ws.y_min_m + hy, y_hi = ws.y_max_m - hy;
  p.x_m = x_lo < x_hi ? rng.uniform(x_lo, x_hi) : 0.5 * (ws.x_min_m + ws.x_max_m);
  p.y_m = y_lo < y_hi ? rng.uniform(y_lo, y_hi) : 0.5 * (ws.y_min_m + ws.y_max_m);
  return p;
}

}  // namespace papertrack::sim::detail
