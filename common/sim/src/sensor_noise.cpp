// Compiled with -fno-math-errno (CMakeLists.txt): std::sqrt may then vectorise.
#include "sensor_noise.hpp"

#include <algorithm>
#include <cmath>

#include "papertrack/sim/hash.hpp"

namespace papertrack::sim::detail {
namespace {

inline float deviate(std::uint32_t key, std::uint32_t index) {
  // The key enters both hashes, so that two seeds give unrelated fields.
  const std::uint32_t h1 = mix32(index ^ key);
  const std::uint32_t h2 = mix32(h1 ^ (key * 0x9e3779b9U + 0x6d2b79f5U));
  const std::uint32_t lanes = (h1 & 0x00FF00FFU) + ((h1 >> 8) & 0x00FF00FFU) + (h2 & 0x00FF00FFU) +
                              ((h2 >> 8) & 0x00FF00FFU);
  const std::uint32_t sum = (lanes & 0xFFFFU) + (lanes >> 16);  // 0..2040, mean 1020
  // A byte's variance is (256^2 - 1) / 12 = 5461.25, eight bytes' 43690 = 209.02^2.
  return (static_cast<float>(sum) - 1020.0f) * (1.0f / 209.0215f);
}

}  // namespace

std::uint32_t noise_key(std::uint32_t seed) {
  return mix32(seed ^ 0x9e3779b9U);
}

float unit_deviate(std::uint32_t key, std::uint32_t index) {
  return deviate(key, index);
}

__attribute__((target_clones("avx2", "default"))) void add_noise_row(
    const float* base, int count, std::uint32_t key, std::uint32_t first_index, float read_variance,
    float shot_gain, std::uint8_t* out) {
  if (shot_gain == 0) {  // one sigma for the row: no square root per pixel
    const float sigma = std::sqrt(read_variance);
    for (int x = 0; x < count; ++x) {
      const float noisy =
          base[x] + sigma * deviate(key, first_index + static_cast<std::uint32_t>(x));
      out[x] = static_cast<std::uint8_t>(std::clamp(noisy + 0.5f, 0.0f, 255.0f));
    }
    return;
  }
  for (int x = 0; x < count; ++x) {
    const float v = base[x];
    const float sigma = std::sqrt(read_variance + shot_gain * std::max(v, 0.0f));
    const float noisy = v + sigma * deviate(key, first_index + static_cast<std::uint32_t>(x));
    out[x] = static_cast<std::uint8_t>(std::clamp(noisy + 0.5f, 0.0f, 255.0f));
  }
}

__attribute__((target_clones("avx2", "default"))) void add_noise_row(const float* base, int count,
                                                                     std::uint32_t key,
                                                                     std::uint32_t first_index,
                                                                     float read_variance,
                                                                     float shot_gain, float* out) {
  for (int x = 0; x < count; ++x) {
    const float v = base[x];
    const float sigma = std::sqrt(read_variance + shot_gain * std::max(v, 0.0f));
    out[x] = v + sigma * deviate(key, first_index + static_cast<std::uint32_t>(x));
  }
}

}  // namespace papertrack::sim::detail
