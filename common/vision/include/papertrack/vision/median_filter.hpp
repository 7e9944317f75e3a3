#pragma once
// 3x3 median of a binary image: a pixel becomes light when at least 5 of its 9 neighbours
// (itself included) are light. Borders replicate the edge pixels. Works on 64 pixels at a time
// with bit-sliced adders.

#include "papertrack/vision/binary_image.hpp"

namespace papertrack::vision {

/// out = median3x3(in); `out` is resized, must not alias `in`. Padding bits of `out` are zero.
/// Where `keep` is given and set, `in` passes unchanged: the median is there to remove noise,
/// which sits near the threshold, not a small dot whose pixels were decided by a wide margin.
void median3x3(const BitImage& in, BitImage& out, const BitImage* keep = nullptr);

}  // namespace papertrack::vision
