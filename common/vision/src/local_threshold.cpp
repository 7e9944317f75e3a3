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

constexpr std::int16_t kNoWideLevel = 0x7fff;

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

// sums[b] += pixels 8b .. 8b+7 of the row (fewer at the row's end).
void add_block_sums(const std::uint8_t* pixels, int width, std::uint32_t* sums) {
  int x = 0;
#if defined(__SSE2__)
  const __m128i zero = _mm_setzero_si128();
  for (; x + 16 <= width; x += 16) {
    const __m128i sad =
        _mm_sad_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(pixels + x)), zero);
    sums[x / 8] += static_cast<std::uint32_t>(_mm_cvtsi128_si32(sad));
    sums[x / 8 + 1] += static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_srli_si128(sad, 8)));
  }
#endif
  for (; x < width; ++x) sums[x / 8] += pixels[x];
}

// Packs the decision I > level into bits, 64 pixels per word, and whether it was decisive
// (|I - level| > margin). Where `wide` holds a level (not kNoWideLevel) the pixel sits in a flat
// window and that level decides instead.
void compare_and_pack(const std::uint8_t* pixels, const std::int16_t* level,
                      const std::int16_t* wide, std::int16_t margin, int width,
                      std::uint64_t* bits, std::uint64_t* decisive) {
  int x = 0;
  int word = 0;
#if defined(__SSE2__)
  const __m128i zero = _mm_setzero_si128();
  const __m128i none = _mm_set1_epi16(kNoWideLevel);
  const __m128i m16 = _mm_set1_epi16(margin);
  struct Decision {
    __m128i light, decisive;
  };
  auto decide = [&](__m128i p16, int at) {
    const __m128i local = _mm_loadu_si128(reinterpret_cast<const __m128i*>(level + at));
    const __m128i w = _mm_loadu_si128(reinterpret_cast<const __m128i*>(wide + at));
    const __m128i use_local = _mm_cmpeq_epi16(w, none);
    const __m128i chosen =
        _mm_or_si128(_mm_and_si128(use_local, local), _mm_andnot_si128(use_local, w));
    const __m128i strong = _mm_or_si128(_mm_cmpgt_epi16(p16, _mm_add_epi16(chosen, m16)),
                                        _mm_cmplt_epi16(p16, _mm_sub_epi16(chosen, m16)));
    return Decision{_mm_cmpgt_epi16(p16, chosen), strong};
  };
  for (; x + 64 <= width; x += 64, ++word) {
    std::uint64_t w = 0, d = 0;
    for (int k = 0; k < 64; k += 16) {
      const __m128i p = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pixels + x + k));
      const Decision lo = decide(_mm_unpacklo_epi8(p, zero), x + k);
      const Decision hi = decide(_mm_unpackhi_epi8(p, zero), x + k + 8);
      const auto light = static_cast<std::uint16_t>(_mm_movemask_epi8(_mm_packs_epi16(lo.light, hi.light)));
      const auto strong =
          static_cast<std::uint16_t>(_mm_movemask_epi8(_mm_packs_epi16(lo.decisive, hi.decisive)));
      w |= static_cast<std::uint64_t>(light) << k;
      d |= static_cast<std::uint64_t>(strong) << k;
    }
    bits[word] = w;
    decisive[word] = d;
  }
#endif
  for (; x < width; x += 64, ++word) {
    std::uint64_t w = 0, d = 0;
    const int n = std::min(64, width - x);
    for (int k = 0; k < n; ++k) {
      const int i = x + k;
      const int chosen = wide[i] == kNoWideLevel ? level[i] : wide[i];
      w |= static_cast<std::uint64_t>(pixels[i] > chosen) << k;
      d |= static_cast<std::uint64_t>(pixels[i] > chosen + margin || pixels[i] < chosen - margin) << k;
    }
    bits[word] = w;
    decisive[word] = d;
  }
}

}  // namespace

int auto_threshold_radius(int width, int height) {
  return std::clamp(std::max(width, height) / 40, 16, kMaxThresholdRadius);
}

// The flat-window fallback, on 8 x 8 blocks: block means, their range over the 3 x 3 blocks
// around (flat when below kFlatRange grey levels: block means average the noise away), and the
// mean over a window kWideFactor times wider. Because those blocks lie inside the local window, a
// pixel is only ever sent to the wide window from a flat neighbourhood, and a non-flat one has
// contrast well inside its local window. Costs do not depend on the window.
void LocalThreshold::wide_levels(const GreyImageView& image, int r, double offset) {
  const int w = image.width, h = image.height;
  const int bw = blocks_x_ = (w + kBlock - 1) / kBlock;
  const int bh = (h + kBlock - 1) / kBlock;
  const std::size_t n = static_cast<std::size_t>(bw) * bh;
  block_mean_.resize(n);
  block_sums_.assign(static_cast<std::size_t>(bw + 1) * (bh + 1), 0);
  // Integral image over blocks: entry (bx + 1, by + 1) sums all blocks up to (bx, by).
  auto integral = [&](int bx, int by) -> std::uint64_t& {
    return block_sums_[static_cast<std::size_t>(by) * (bw + 1) + bx];
  };
  // Block sums, a row at a time: SAD against zero adds eight bytes in one instruction.
  row_block_sums_.assign(bw, 0);
  for (int by = 0; by < bh; ++by) {
    const int y_end = std::min(h, (by + 1) * kBlock);
    std::fill(row_block_sums_.begin(), row_block_sums_.end(), 0u);
    for (int y = by * kBlock; y < y_end; ++y) add_block_sums(image.row(y), w, row_block_sums_.data());
    for (int bx = 0; bx < bw; ++bx) {
      const std::uint32_t sum = row_block_sums_[bx];
      const int count = (std::min(w, (bx + 1) * kBlock) - bx * kBlock) * (y_end - by * kBlock);
      block_mean_[static_cast<std::size_t>(by) * bw + bx] = static_cast<std::int16_t>(sum / count);
      integral(bx + 1, by + 1) = sum + integral(bx, by + 1) + integral(bx + 1, by) - integral(bx, by);
    }
  }
  // Range of block means over the 3 x 3 blocks around block b, which lie inside [x - r, x + r]
  // for every x of block b when r >= 15: separable running max and min. Keeping this
  // neighbourhood at most half the local window matters: a pixel whose local window only grazes
  // an edge sees too little of it to clear the offset, and must go to the wide window too.
  const int k = 1;
  if (r < 2 * kBlock - 1) {  // window too small for the fallback: the plain rule everywhere
    wide_level_.assign(n, kNoWideLevel);
    return;
  }
  range_max_.resize(n);
  range_min_.resize(n);
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      std::int16_t hi = 0, lo = 255;
      for (int x = std::max(0, bx - k); x <= std::min(bw - 1, bx + k); ++x) {
        const std::int16_t m = block_mean_[static_cast<std::size_t>(by) * bw + x];
        hi = std::max(hi, m);
        lo = std::min(lo, m);
      }
      range_max_[static_cast<std::size_t>(by) * bw + bx] = hi;
      range_min_[static_cast<std::size_t>(by) * bw + bx] = lo;
    }
  const int wide_k = std::max(1, (kWideFactor * r + kBlock / 2) / kBlock);
  wide_level_.resize(n);
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      std::int16_t hi = 0, lo = 255;
      for (int y = std::max(0, by - k); y <= std::min(bh - 1, by + k); ++y) {
        hi = std::max(hi, range_max_[static_cast<std::size_t>(y) * bw + bx]);
        lo = std::min(lo, range_min_[static_cast<std::size_t>(y) * bw + bx]);
      }
      std::int16_t& out = wide_level_[static_cast<std::size_t>(by) * bw + bx];
      if (hi - lo >= kFlatRange) {
        out = kNoWideLevel;
        continue;
      }
      const int x0 = std::max(0, bx - wide_k), x1 = std::min(bw, bx + wide_k + 1);
      const int y0 = std::max(0, by - wide_k), y1 = std::min(bh, by + wide_k + 1);
      const std::uint64_t sum = integral(x1, y1) - integral(x0, y1) - integral(x1, y0) + integral(x0, y0);
      const int px = (std::min(w, x1 * kBlock) - x0 * kBlock) * (std::min(h, y1 * kBlock) - y0 * kBlock);
      out = level_of(0, 0.0f, static_cast<float>(static_cast<double>(sum) / px + offset));
    }
}

void LocalThreshold::apply(const GreyImageView& image, int r, double offset, BitImage& out,
                           BitImage* decisive, int decisive_margin) {
  if (image.empty()) throw std::invalid_argument("LocalThreshold: empty image");
  if (r < 1 || r > kMaxThresholdRadius)
    throw std::invalid_argument("LocalThreshold: radius must be in 1.." +
                                std::to_string(kMaxThresholdRadius));
  if (!(std::abs(offset) <= 255.0))
    throw std::invalid_argument("LocalThreshold: offset must be within +-255 grey levels");
  const int w = image.width, h = image.height;
  out.resize(w, h);
  BitImage& strong = decisive ? *decisive : scratch_decisive_;
  strong.resize(w, h);
  const auto margin = static_cast<std::int16_t>(std::clamp(decisive_margin, 0, 255));
  column_sums_.assign(w, 0);
  prefix_.resize(w + 1);
  level_.resize(w + 16);  // SIMD reads past the row end stay inside the buffer
  inverse_count_x_.resize(w);
  for (int x = 0; x < w; ++x)
    inverse_count_x_[x] = 1.0f / static_cast<float>(std::min(w, x + r + 1) - std::max(0, x - r));

  wide_row_.resize(static_cast<std::size_t>((w + kBlock - 1) / kBlock) * kBlock + 16);
  wide_levels(image, r, offset);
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
    if (y % kBlock == 0) {
      const std::int16_t* blocks = wide_level_.data() + static_cast<std::size_t>(y / kBlock) * blocks_x_;
      for (int b = 0; b < blocks_x_; ++b) std::fill_n(wide_row_.data() + b * kBlock, kBlock, blocks[b]);
    }
    compare_and_pack(image.row(y), level_.data(), wide_row_.data(), margin, w, out.row(y),
                     strong.row(y));
  }
}

std::size_t LocalThreshold::capacity_bytes() const {
  return column_sums_.capacity() * sizeof(std::uint16_t) +
         prefix_.capacity() * sizeof(std::uint32_t) + inverse_count_x_.capacity() * sizeof(float) +
         level_.capacity() * sizeof(std::int16_t) +
         block_sums_.capacity() * sizeof(std::uint64_t) +
         scratch_decisive_.capacity_bytes() + (block_mean_.capacity() + range_max_.capacity() + range_min_.capacity() +
          wide_level_.capacity() + wide_row_.capacity()) * sizeof(std::int16_t);
}

}  // namespace papertrack::vision
