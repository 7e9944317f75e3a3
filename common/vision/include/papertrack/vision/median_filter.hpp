#pragma once
// 3x3 median of a binary image: a pixel becomes light when at least 5 of its 9 neighbours
// (itself included) are light. Borders replicate the edge pixels. Works on 64 pixels at a time
// with bit-sliced adders.

#include <cstdint>
#include <vector>

#include "papertrack/vision/binary_image.hpp"

namespace papertrack::vision {

class MedianFilter {
 public:
  /// out = median3x3(in); `out` is resized, must not alias `in`. Padding bits of `out` are zero.
  /// Where `keep` is given and set, `in` passes unchanged: the median is there to remove noise,
  /// which sits near the threshold, not a small dot whose pixels were decided by a wide margin.
  void apply(const BitImage& in, BitImage& out, const BitImage* keep = nullptr);
  std::size_t capacity_bytes() const { return rows_.capacity() * sizeof(std::uint64_t); }

 private:
  std::vector<std::uint64_t> rows_;  // three padded rows
};

}  // namespace papertrack::vision
