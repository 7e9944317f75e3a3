#pragma once
// The mesh renderer's last pass: sensor noise on every pixel of a row, then rounding. The noise
// is counter-based (a hash of a key and the pixel's index), so a pixel's deviate depends on the
// seed and its position only, never on the order of evaluation, and the loop vectorises.

#include <cstdint>

namespace papertrack::sim::detail {

/// The key of a seed.
std::uint32_t noise_key(std::uint32_t seed);

/// The standardised deviate (mean 0, variance 1, within +-4.9) of pixel `index` under `key`: the
/// sum of eight uniform bytes of two hashes.
float unit_deviate(std::uint32_t key, std::uint32_t index);

/// out[x] = base[x] + sqrt(read_variance + shot_gain * max(base[x], 0)) * unit_deviate(key,
/// first_index + x), rounded to nearest and saturated to 0..255 for 8-bit output.
void add_noise_row(const float* base, int count, std::uint32_t key, std::uint32_t first_index,
                   float read_variance, float shot_gain, std::uint8_t* out);
void add_noise_row(const float* base, int count, std::uint32_t key, std::uint32_t first_index,
                   float read_variance, float shot_gain, float* out);

}  // namespace papertrack::sim::detail
