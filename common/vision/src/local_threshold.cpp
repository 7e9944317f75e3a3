#include "papertrack/vision/local_threshold.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#if defined(__x86_64__)
#include <immintrin.h>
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

// prefix[x] = sum of sums[0..x), the row's running sum.
void prefix_sum_scalar(const std::uint16_t* sums, int begin, int width, std::uint32_t* prefix) {
  std::uint32_t total = prefix[begin];
  for (int i = begin; i < width; ++i) prefix[i + 1] = total += sums[i];
}

#if defined(__x86_64__) && defined(__GNUC__)
// Eight lanes at a time: an in-register scan of each block, then the running total of the
// blocks before it. The total's dependency chain is one add per block, not one per pixel.
__attribute__((target("avx2"))) void prefix_sum_avx2(const std::uint16_t* sums, int width,
                                                     std::uint32_t* prefix) {
  prefix[0] = 0;
  __m256i carry = _mm256_setzero_si256();
  const __m256i last = _mm256_set1_epi32(7);
  int i = 0;
  for (; i + 8 <= width; i += 8) {
    __m256i x = _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(sums + i)));
    x = _mm256_add_epi32(x, _mm256_slli_si256(x, 4));
    x = _mm256_add_epi32(x, _mm256_slli_si256(x, 8));
    // The upper 128-bit lane still lacks the lower lane's total.
    const __m256i low_total = _mm256_shuffle_epi32(_mm256_permute2x128_si256(x, x, 0x08), 0xff);
    x = _mm256_add_epi32(x, low_total);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(prefix + i + 1), _mm256_add_epi32(x, carry));
    carry = _mm256_add_epi32(carry, _mm256_permutevar8x32_epi32(x, last));
  }
  prefix_sum_scalar(sums, i, width, prefix);
}
#endif

void prefix_sum(const std::uint16_t* sums, int width, std::uint32_t* prefix) {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool has_avx2 = __builtin_cpu_supports("avx2");
  if (has_avx2) return prefix_sum_avx2(sums, width, prefix);
#endif
  prefix[0] = 0;
  prefix_sum_scalar(sums, 0, width, prefix);
}

// Integer threshold level per pixel: light iff I > level. For integer I, I > m + offset holds
// exactly when I > floor(m + offset). Truncation after a +256 shift is floor for values above
// -256, and every level fits 16 bits because |offset| <= 255 (checked in apply()).
inline std::int16_t level_of(std::int32_t box, float inverse_count, float offset) {
  const float v = static_cast<float>(box) * inverse_count + (offset + 256.0f);
  return static_cast<std::int16_t>(static_cast<std::int32_t>(v) - 256);
}

PAPERTRACK_HOT_LOOP
void levels_interior(const std::uint32_t* prefix, int x_begin, int x_end, int r, float inverse_count,
                     float offset, std::int16_t* level) {
  // Signed: box sums stay below 2^24, and int -> float converts in one instruction.
  for (int x = x_begin; x < x_end; ++x)
    level[x] = level_of(static_cast<std::int32_t>(prefix[x + r + 1] - prefix[x - r]),
                        inverse_count, offset);
}

void levels_border(const std::uint32_t* prefix, int x_begin, int x_end, int r, int width,
                   const float* inverse_count_x, float inverse_count_y, float offset,
                   std::int16_t* level) {
  for (int x = x_begin; x < x_end; ++x) {
    const int lo = std::max(0, x - r), hi = std::min(width, x + r + 1);
    level[x] = level_of(static_cast<std::int32_t>(prefix[hi] - prefix[lo]),
                        inverse_count_x[x] * inverse_count_y, offset);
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
  if (!(std::abs(offset) <= 255.0))
    throw std::invalid_argument("LocalThreshold: offset must be within +-255 grey levels");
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
