#include "papertrack/vision/local_threshold.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "simd.hpp"

namespace papertrack::vision {
namespace {

// Column sums of the window rows, moved one row down: add the row entering, drop the one leaving.
PAPERTRACK_HOT_LOOP
void add_row(std::uint16_t* sums, const std::uint8_t* row, int width) {
  for (int x = 0; x < width; ++x) sums[x] = static_cast<std::uint16_t>(sums[x] + row[x]);
}
PAPERTRACK_HOT_LOOP
void subtract_row(std::uint16_t* sums, const std::uint8_t* row, int width) {
  for (int x = 0; x < width; ++x) sums[x] = static_cast<std::uint16_t>(sums[x] - row[x]);
}

// prefix[x] = sum of sums[0..x). Four independent chains over the quarters of the row keep the
// adder busy; the quarter offsets are added afterwards.
void prefix_sum(const std::uint16_t* sums, int width, std::uint32_t* prefix) {
  const int q = width / 4;
  std::uint32_t a = 0, b = 0, c = 0, d = 0;
  prefix[0] = 0;
  for (int i = 0; i < q; ++i) {
    a += sums[i];
    b += sums[i + q];
    c += sums[i + 2 * q];
    d += sums[i + 3 * q];
    prefix[i + 1] = a;
    prefix[i + q + 1] = b;
    prefix[i + 2 * q + 1] = c;
    prefix[i + 3 * q + 1] = d;
  }
  std::uint32_t tail = d;
  for (int i = 4 * q; i < width; ++i) prefix[i + 1] = tail += sums[i];
  // Quarters 1..3 (and the tail) still lack the sums of the quarters before them.
  const std::uint32_t offset1 = a, offset2 = a + b, offset3 = a + b + c;
  for (int i = q + 1; i <= 2 * q; ++i) prefix[i] += offset1;
  for (int i = 2 * q + 1; i <= 3 * q; ++i) prefix[i] += offset2;
  for (int i = 3 * q + 1; i <= width; ++i) prefix[i] += offset3;
}

// Integer threshold level per pixel: light iff I > level. For integer I, I > m + offset holds
// exactly when I > floor(m + offset). Truncation after a +256 shift is floor for values > -256.
PAPERTRACK_HOT_LOOP
void levels_interior(const std::uint32_t* prefix, int x_begin, int x_end, int r, float inverse_count,
                     float offset, std::int16_t* level) {
  for (int x = x_begin; x < x_end; ++x) {
    const float mean = static_cast<float>(prefix[x + r + 1] - prefix[x - r]) * inverse_count;
    const float v = std::min(std::max(mean + offset + 256.0f, 255.0f), 511.0f);
    level[x] = static_cast<std::int16_t>(static_cast<int>(v) - 256);
  }
}

void levels_border(const std::uint32_t* prefix, int x_begin, int x_end, int r, int width,
                   const float* inverse_count_x, float inverse_count_y, float offset,
                   std::int16_t* level) {
  for (int x = x_begin; x < x_end; ++x) {
    const int lo = std::max(0, x - r), hi = std::min(width, x + r + 1);
    const float mean =
        static_cast<float>(prefix[hi] - prefix[lo]) * inverse_count_x[x] * inverse_count_y;
    const float v = std::min(std::max(mean + offset + 256.0f, 255.0f), 511.0f);
    level[x] = static_cast<std::int16_t>(static_cast<int>(v) - 256);
  }
}

// Packs (I > level) into bits, 64 pixels per word.
void compare_and_pack(const std::uint8_t* pixels, const std::int16_t* level, int width,
                      std::uint64_t* bits) {
  int x = 0;
  int word = 0;
#if defined(__SSE2__)
  const __m128i zero = _mm_setzero_si128();
  for (; x + 64 <= width; x += 64, ++word) {
    std::uint64_t w = 0;
    for (int k = 0; k < 64; k += 16) {
      const __m128i p = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pixels + x + k));
      const __m128i lo = _mm_unpacklo_epi8(p, zero), hi = _mm_unpackhi_epi8(p, zero);
      const __m128i llo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(level + x + k));
      const __m128i lhi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(level + x + k + 8));
      const __m128i m = _mm_packs_epi16(_mm_cmpgt_epi16(lo, llo), _mm_cmpgt_epi16(hi, lhi));
      w |= static_cast<std::uint64_t>(static_cast<std::uint16_t>(_mm_movemask_epi8(m))) << k;
    }
    bits[word] = w;
  }
#endif
  for (; x < width; x += 64, ++word) {
    std::uint64_t w = 0;
    const int n = std::min(64, width - x);
    for (int k = 0; k < n; ++k)
      w |= static_cast<std::uint64_t>(pixels[x + k] > level[x + k]) << k;
    bits[word] = w;
  }
}

}  // namespace

int auto_threshold_radius(int width, int height) {
  return std::clamp(std::max(width, height) / 40, 8, kMaxThresholdRadius);
}

void LocalThreshold::apply(const GreyImageView& image, int r, double offset, BitImage& out) {
  if (image.empty()) throw std::invalid_argument("LocalThreshold: empty image");
  if (r < 1 || r > kMaxThresholdRadius)
    throw std::invalid_argument("LocalThreshold: radius must be in 1.." +
                                std::to_string(kMaxThresholdRadius));
  const int w = image.width, h = image.height;
  out.resize(w, h);
  column_sums_.assign(w, 0);
  prefix_.resize(w + 1);
  level_.resize(w + 16);  // SIMD reads past the row end stay inside the buffer
  inverse_count_x_.resize(w);
  for (int x = 0; x < w; ++x)
    inverse_count_x_[x] = 1.0f / static_cast<float>(std::min(w, x + r + 1) - std::max(0, x - r));

  for (int y = 0; y <= std::min(h - 1, r); ++y) add_row(column_sums_.data(), image.row(y), w);
  const float off = static_cast<float>(offset);
  // Interior columns have a full-width window; the others use their clipped width.
  const int interior_begin = std::min(r, w), interior_end = std::max(interior_begin, w - r);
  for (int y = 0; y < h; ++y) {
    if (y > 0) {
      if (y + r < h) add_row(column_sums_.data(), image.row(y + r), w);
      if (y - r - 1 >= 0) subtract_row(column_sums_.data(), image.row(y - r - 1), w);
    }
    const int count_y = std::min(h - 1, y + r) - std::max(0, y - r) + 1;
    const float inverse_count_y = 1.0f / static_cast<float>(count_y);
    prefix_sum(column_sums_.data(), w, prefix_.data());
    levels_border(prefix_.data(), 0, interior_begin, r, w, inverse_count_x_.data(), inverse_count_y,
                  off, level_.data());
    levels_interior(prefix_.data(), interior_begin, interior_end, r,
                    inverse_count_y / static_cast<float>(2 * r + 1), off, level_.data());
    levels_border(prefix_.data(), interior_end, w, r, w, inverse_count_x_.data(), inverse_count_y,
                  off, level_.data());
    compare_and_pack(image.row(y), level_.data(), w, out.row(y));
  }
}

std::size_t LocalThreshold::capacity_bytes() const {
  return column_sums_.capacity() * sizeof(std::uint16_t) +
         prefix_.capacity() * sizeof(std::uint32_t) + inverse_count_x_.capacity() * sizeof(float) +
         level_.capacity() * sizeof(std::int16_t);
}

}  // namespace papertrack::vision
