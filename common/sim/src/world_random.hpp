#pragma once
// Random numbers for the world's scenarios that are the same on every platform: std::mt19937's
// output sequence is fixed by the standard, its distributions are not, so we map its words
// ourselves.

#include <cstdint>
#include <random>
#include <string_view>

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

}  // namespace papertrack::sim::detail
