#pragma once
// The integer hash behind the simulator's deterministic randomness (the supersampler's jitter,
// the sensor noise): values depend only on their inputs, never on evaluation order or threads.

#include <cstdint>

namespace papertrack::sim::detail {

/// A 32-bit integer mixer with good avalanche (every input bit flips about half the output
/// bits): Chris Wellons' "lowbias32" (xor-shift, multiply, twice, xor-shift). A bijection on
/// uint32_t, 0 -> 0. Inline and branch-free, so that the noise loop vectorises.
inline std::uint32_t mix32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

}  // namespace papertrack::sim::detail
