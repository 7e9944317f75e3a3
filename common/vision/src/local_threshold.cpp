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
  for (int x = 0; x < width; ++x)
    sums[x] = static_cast<std::uint16_t>(sums[x] + row[x]);
}
PAPERTRACK_HOT_LOOP
void add_and_subtract_rows(std::uint16_t* sums, const std::uint8_t* entering,
                           const std::uint8_t* leaving, int width) {
  for (int x = 0; x < width; ++x)
    sums[x] = static_cast<std::uint16_t>(sums[x] + entering[x] - leaving[x]);
}
PAPERTRACK_HOT_LOOP
void subtract_row(std::uint16_t* sums, const std::uint8_t* row, int width) {
  for (int x = 0; x < width; ++x)
    sums[x] = static_cast<std::uint16_t>(sums[x] - row[x]);
}

// prefix[x] = sum of sums[0..x), the row's running sum.
void prefix_sum_scalar(const std::uint16_t* sums, int begin, int width, std::uint32_t* prefix) {
  std::uint32_t total = prefix[begin];
  for (int i = begin; i < width; ++i)
    prefix[i + 1] = total += sums[i];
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
  if (has_avx2) return prefix_sum_avx2(sums, width, prefix);  // (before kHasAvx2 is declared)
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

// Levels of a row: the window of x spans prefix[x - r .. x + r + 1), which the caller pads
// beyond both ends of the row (zeros before, the row total after) so that clipped windows need
// no special case; inverse_count_x[x] is 1 / the clipped window width.
void levels_portable(const std::uint32_t* prefix, int x_begin, int x_end, int r,
                     const float* inverse_count_x, float inverse_count_y, float offset,
                     std::int16_t* level) {
  for (int x = x_begin; x < x_end; ++x)
    level[x] = level_of(static_cast<std::int32_t>(prefix[x + r + 1] - prefix[x - r]),
                        inverse_count_x[x] * inverse_count_y, offset);
}

// Packs the decision I > level into bits, 64 pixels per word, and whether it was decisive
// (|I - level| > margin). Where `wide` holds a level (not kNoWideLevel) the pixel sits in a flat
// window and that level decides instead.
void compare_and_pack_portable(const std::uint8_t* pixels, const std::int16_t* level,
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
      const auto light =
          static_cast<std::uint16_t>(_mm_movemask_epi8(_mm_packs_epi16(lo.light, hi.light)));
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
      d |= static_cast<std::uint64_t>(pixels[i] > chosen + margin || pixels[i] < chosen - margin)
           << k;
    }
    bits[word] = w;
    decisive[word] = d;
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
// The same two loops on 256-bit registers: 16 levels and 32 decisions per step. (Helpers are
// functions, not lambdas: a lambda does not inherit its enclosing function's target.)
#define PAPERTRACK_AVX2 __attribute__((target("avx2,fma"), always_inline)) inline

PAPERTRACK_AVX2 __m256i eight_levels(const std::uint32_t* prefix, const float* inverse_count_x,
                                     int x, int r, __m256 inverse_count_y, __m256 shift) {
  const __m256i hi = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(prefix + x + r + 1));
  const __m256i lo = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(prefix + x - r));
  const __m256 scale = _mm256_mul_ps(_mm256_loadu_ps(inverse_count_x + x), inverse_count_y);
  return _mm256_cvttps_epi32(
      _mm256_fmadd_ps(_mm256_cvtepi32_ps(_mm256_sub_epi32(hi, lo)), scale, shift));
}

__attribute__((target("avx2,fma"))) void levels_avx2(const std::uint32_t* prefix, int x_begin,
                                                     int x_end, int r, const float* inverse_count_x,
                                                     float inverse_count_y, float offset,
                                                     std::int16_t* level) {
  const __m256 row_scale = _mm256_set1_ps(inverse_count_y), shift = _mm256_set1_ps(offset + 256.0f);
  const __m256i bias = _mm256_set1_epi16(256);
  int x = x_begin;
  for (; x + 16 <= x_end; x += 16) {
    // packs interleaves the 128-bit halves; the permute puts the 16 levels back in order.
    const __m256i packed = _mm256_permute4x64_epi64(
        _mm256_packs_epi32(eight_levels(prefix, inverse_count_x, x, r, row_scale, shift),
                           eight_levels(prefix, inverse_count_x, x + 8, r, row_scale, shift)),
        0xd8);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(level + x), _mm256_sub_epi16(packed, bias));
  }
  levels_portable(prefix, x, x_end, r, inverse_count_x, inverse_count_y, offset, level);
}

// Light and decisive masks of 16 pixels, as 16-bit lanes.
PAPERTRACK_AVX2 __m256i decide16(const std::uint8_t* pixels, const std::int16_t* level,
                                 const std::int16_t* wide, int at, __m256i margin,
                                 __m256i& strong) {
  const __m256i p =
      _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(pixels + at)));
  const __m256i local = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(level + at));
  const __m256i w = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(wide + at));
  const __m256i chosen =
      _mm256_blendv_epi8(w, local, _mm256_cmpeq_epi16(w, _mm256_set1_epi16(kNoWideLevel)));
  strong = _mm256_or_si256(_mm256_cmpgt_epi16(p, _mm256_add_epi16(chosen, margin)),
                           _mm256_cmpgt_epi16(_mm256_sub_epi16(chosen, margin), p));
  return _mm256_cmpgt_epi16(p, chosen);
}

PAPERTRACK_AVX2 std::uint64_t mask32(__m256i a, __m256i b) {
  return static_cast<std::uint32_t>(
      _mm256_movemask_epi8(_mm256_permute4x64_epi64(_mm256_packs_epi16(a, b), 0xd8)));
}

__attribute__((target("avx2,fma"))) void compare_and_pack_avx2(
    const std::uint8_t* pixels, const std::int16_t* level, const std::int16_t* wide,
    std::int16_t margin, int width, std::uint64_t* bits, std::uint64_t* decisive) {
  const __m256i m16 = _mm256_set1_epi16(margin);
  int x = 0, word = 0;
  for (; x + 64 <= width; x += 64, ++word) {
    __m256i s0, s1, s2, s3;
    const __m256i l0 = decide16(pixels, level, wide, x, m16, s0);
    const __m256i l1 = decide16(pixels, level, wide, x + 16, m16, s1);
    const __m256i l2 = decide16(pixels, level, wide, x + 32, m16, s2);
    const __m256i l3 = decide16(pixels, level, wide, x + 48, m16, s3);
    bits[word] = mask32(l0, l1) | mask32(l2, l3) << 32;
    decisive[word] = mask32(s0, s1) | mask32(s2, s3) << 32;
  }
  if (x < width)
    compare_and_pack_portable(pixels + x, level + x, wide + x, margin, width - x, bits + word,
                              decisive + word);
}

// Levels and decisions of a whole row in one pass: the levels never leave the registers.
__attribute__((target("avx2,fma"))) void threshold_row_avx2(
    const std::uint32_t* prefix, int r, const float* inverse_count_x, float inverse_count_y,
    float offset, const std::uint8_t* pixels, const std::int16_t* wide, std::int16_t margin,
    int width, std::int16_t* level_tail, std::uint64_t* bits, std::uint64_t* decisive) {
  const __m256 row_scale = _mm256_set1_ps(inverse_count_y), shift = _mm256_set1_ps(offset + 256.0f);
  const __m256i bias = _mm256_set1_epi16(256), m16 = _mm256_set1_epi16(margin);
  const __m256i none = _mm256_set1_epi16(kNoWideLevel);
  int x = 0, word = 0;
  for (; x + 64 <= width; x += 64, ++word) {
    __m256i light[4], strong[4];
    for (int k = 0; k < 4; ++k) {
      const int at = x + 16 * k;
      const __m256i local = _mm256_sub_epi16(
          _mm256_permute4x64_epi64(
              _mm256_packs_epi32(
                  eight_levels(prefix, inverse_count_x, at, r, row_scale, shift),
                  eight_levels(prefix, inverse_count_x, at + 8, r, row_scale, shift)),
              0xd8),
          bias);
      const __m256i p =
          _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(pixels + at)));
      const __m256i w = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(wide + at));
      const __m256i chosen = _mm256_blendv_epi8(w, local, _mm256_cmpeq_epi16(w, none));
      strong[k] = _mm256_or_si256(_mm256_cmpgt_epi16(p, _mm256_add_epi16(chosen, m16)),
                                  _mm256_cmpgt_epi16(_mm256_sub_epi16(chosen, m16), p));
      light[k] = _mm256_cmpgt_epi16(p, chosen);
    }
    bits[word] = mask32(light[0], light[1]) | mask32(light[2], light[3]) << 32;
    decisive[word] = mask32(strong[0], strong[1]) | mask32(strong[2], strong[3]) << 32;
  }
  if (x < width) {  // the last partial word
    levels_portable(prefix, x, width, r, inverse_count_x, inverse_count_y, offset, level_tail);
    compare_and_pack_portable(pixels + x, level_tail + x, wide + x, margin, width - x, bits + word,
                              decisive + word);
  }
}

const bool kHasAvx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#endif

void levels(const std::uint32_t* prefix, int x_begin, int x_end, int r,
            const float* inverse_count_x, float inverse_count_y, float offset,
            std::int16_t* level) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (kHasAvx2)
    return levels_avx2(prefix, x_begin, x_end, r, inverse_count_x, inverse_count_y, offset, level);
#endif
  levels_portable(prefix, x_begin, x_end, r, inverse_count_x, inverse_count_y, offset, level);
}

void compare_and_pack(const std::uint8_t* pixels, const std::int16_t* level,
                      const std::int16_t* wide, std::int16_t margin, int width, std::uint64_t* bits,
                      std::uint64_t* decisive) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (kHasAvx2) return compare_and_pack_avx2(pixels, level, wide, margin, width, bits, decisive);
#endif
  compare_and_pack_portable(pixels, level, wide, margin, width, bits, decisive);
}

}  // namespace

int wide_threshold_radius(int radius_px, int width, int height) {
  return std::max(kWideFactor * radius_px, std::max(width, height) / 10);
}

int auto_threshold_radius(int width, int height) {
  return std::clamp(std::max(width, height) / 80, 16, kMaxThresholdRadius);
}

// The flat-window fallback, on 8 x 8 blocks: block means, their range over the 3 x 3 blocks
// around (flat when below kFlatRange grey levels: block means average the noise away), and the
// mean over a window kWideFactor times wider. Because those blocks lie inside the local window, a
// pixel is only ever sent to the wide window from a flat neighbourhood, and a non-flat one has
// contrast well inside its local window. Costs do not depend on the window.
// out[b] = the cell's level where the 3 x 3 range of block means is below kFlatRange, else none.
void flat_select_portable(const std::int16_t* __restrict up_hi, const std::int16_t* __restrict mid_hi,
                 const std::int16_t* __restrict down_hi, const std::int16_t* __restrict up_lo,
                 const std::int16_t* __restrict mid_lo, const std::int16_t* __restrict down_lo,
                 const std::int16_t* __restrict cell, int blocks, std::int16_t* __restrict out) {
  for (int bx = 0; bx < blocks; ++bx) {
    const std::int16_t hi = std::max(std::max(up_hi[bx], mid_hi[bx]), down_hi[bx]);
    const std::int16_t lo = std::min(std::min(up_lo[bx], mid_lo[bx]), down_lo[bx]);
    const auto range = static_cast<std::int16_t>(hi - lo);
    out[bx] = range >= kFlatRange ? kNoWideLevel : cell[bx];
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
PAPERTRACK_AVX2 __m256i load(const std::int16_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

__attribute__((target("avx2,fma"))) void flat_select_avx2(
    const std::int16_t* up_hi, const std::int16_t* mid_hi, const std::int16_t* down_hi,
    const std::int16_t* up_lo, const std::int16_t* mid_lo, const std::int16_t* down_lo,
    const std::int16_t* cell, int blocks, std::int16_t* out) {
  const __m256i below = _mm256_set1_epi16(kFlatRange - 1), none = _mm256_set1_epi16(kNoWideLevel);
  int bx = 0;
  for (; bx + 16 <= blocks; bx += 16) {
    const __m256i hi = _mm256_max_epi16(_mm256_max_epi16(load(up_hi + bx), load(mid_hi + bx)), load(down_hi + bx));
    const __m256i lo = _mm256_min_epi16(_mm256_min_epi16(load(up_lo + bx), load(mid_lo + bx)), load(down_lo + bx));
    const __m256i busy = _mm256_cmpgt_epi16(_mm256_sub_epi16(hi, lo), below);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + bx), _mm256_blendv_epi8(load(cell + bx), none, busy));
  }
  flat_select_portable(up_hi + bx, mid_hi + bx, down_hi + bx, up_lo + bx, mid_lo + bx, down_lo + bx,
                       cell + bx, blocks - bx, out + bx);
}
#endif

void flat_select(const std::int16_t* up_hi, const std::int16_t* mid_hi, const std::int16_t* down_hi,
                 const std::int16_t* up_lo, const std::int16_t* mid_lo, const std::int16_t* down_lo,
                 const std::int16_t* cell, int blocks, std::int16_t* out) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (kHasAvx2) return flat_select_avx2(up_hi, mid_hi, down_hi, up_lo, mid_lo, down_lo, cell, blocks, out);
#endif
  flat_select_portable(up_hi, mid_hi, down_hi, up_lo, mid_lo, down_lo, cell, blocks, out);
}

// Sums of the 4 x 4 blocks of one block row (four image rows).
void block_row_sums_portable(const GreyImageView& image, int y_begin, int y_end, int bx_begin,
                             int blocks, std::uint32_t* sums) {
  const int w = image.width;
  for (int bx = bx_begin; bx < blocks; ++bx) {
    std::uint32_t sum = 0;
    for (int y = y_begin; y < y_end; ++y)
      for (int x = bx * 4; x < std::min(w, bx * 4 + 4); ++x)
        sum += image.row(y)[x];
    sums[bx] = sum;
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
// Eight blocks per step: bytes pairwise to 16 bits, pairs to 32 bits, rows added.
__attribute__((target("avx2"))) void block_row_sums_avx2(const GreyImageView& image, int y_begin,
                                                         int y_end, int blocks,
                                                         std::uint32_t* sums) {
  const __m256i ones8 = _mm256_set1_epi8(1), ones16 = _mm256_set1_epi16(1);
  int bx = 0;
  for (; (bx + 8) * 4 <= image.width; bx += 8) {
    __m256i acc = _mm256_setzero_si256();
    for (int y = y_begin; y < y_end; ++y) {
      const __m256i px =
          _mm256_loadu_si256(reinterpret_cast<const __m256i*>(image.row(y) + bx * 4));
      acc = _mm256_add_epi32(acc, _mm256_madd_epi16(_mm256_maddubs_epi16(px, ones8), ones16));
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(sums + bx), acc);
  }
  block_row_sums_portable(image, y_begin, y_end, bx, blocks, sums);
}
#endif

void block_row_sums(const GreyImageView& image, int y_begin, int y_end, int blocks,
                    std::uint32_t* sums) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (kHasAvx2) return block_row_sums_avx2(image, y_begin, y_end, blocks, sums);
#endif
  block_row_sums_portable(image, y_begin, y_end, 0, blocks, sums);
}

void LocalThreshold::wide_levels(const GreyImageView& image, int r, double offset) {
  static_assert(kBlock == 4, "block_row_sums works on 4 x 4 blocks");
  const int w = image.width, h = image.height;
  const int bw = blocks_x_ = (w + kBlock - 1) / kBlock;
  const int bh = (h + kBlock - 1) / kBlock;
  const std::size_t n = static_cast<std::size_t>(bw) * bh;
  if (r < 2 * (2 * kBlock - 1)) {  // window too small for the fallback: the plain rule everywhere
    wide_level_.assign(n, kNoWideLevel);
    return;
  }
  // The wide window works on cells of kCell x kCell blocks (16 x 16 px): it varies slowly.
  constexpr int kCell = 4;
  const int cw = (bw + kCell - 1) / kCell, ch = (bh + kCell - 1) / kCell;
  cell_integral_.assign(static_cast<std::size_t>(cw + 1) * (ch + 1), 0);
  auto integral = [&](int cx, int cy) -> std::uint64_t& {
    return cell_integral_[static_cast<std::size_t>(cy) * (cw + 1) + cx];
  };
  // Block means on a grid padded by one block on every side (edges replicated).
  const int pw = bw + 2;
  block_mean_.resize(static_cast<std::size_t>(pw) * (bh + 2));
  auto mean_at = [&](int bx, int by) -> std::int16_t& {  // padded coordinates
    return block_mean_[static_cast<std::size_t>(by) * pw + bx];
  };
  row_block_sums_.resize(static_cast<std::size_t>(cw) * kCell + 8);
  cell_sums_.assign(cw, 0);
  for (int by = 0; by < bh; ++by) {
    const int y_begin = by * kBlock, y_end = std::min(h, y_begin + kBlock);
    block_row_sums(image, y_begin, y_end, bw, row_block_sums_.data());
    std::int16_t* means = &mean_at(1, by + 1);
    const std::uint32_t* sums = row_block_sums_.data();
    if (y_end - y_begin == kBlock && w % kBlock == 0) {
      for (int bx = 0; bx < bw; ++bx)
        means[bx] = static_cast<std::int16_t>(sums[bx] >> 4);
    } else {  // the image's last, partial blocks
      for (int bx = 0; bx < bw; ++bx) {
        const int count = (std::min(w, bx * kBlock + kBlock) - bx * kBlock) * (y_end - y_begin);
        means[bx] = static_cast<std::int16_t>(sums[bx] / static_cast<std::uint32_t>(count));
      }
    }
    means[-1] = means[0];
    means[bw] = means[bw - 1];
    // Sums past the last block are zero (row_block_sums_ is padded), so cells add four each.
    std::fill(row_block_sums_.begin() + bw, row_block_sums_.end(), 0u);
    for (int cx = 0; cx < cw; ++cx)
      cell_sums_[cx] += sums[4 * cx] + sums[4 * cx + 1] + sums[4 * cx + 2] + sums[4 * cx + 3];
    if ((by + 1) % kCell == 0 || by == bh - 1) {  // a row of cells is complete
      const int cy = by / kCell;
      std::uint64_t running = 0;
      for (int cx = 0; cx < cw; ++cx) {
        running += cell_sums_[cx];
        integral(cx + 1, cy + 1) = integral(cx + 1, cy) + running;
      }
      std::fill(cell_sums_.begin(), cell_sums_.end(), 0u);
    }
  }
  std::copy_n(&mean_at(0, 1), pw, &mean_at(0, 0));
  std::copy_n(&mean_at(0, bh), pw, &mean_at(0, bh + 1));

  // Range of block means over the 3 x 3 blocks around each block, which lie within half the local
  // window of every pixel of the centre block when r >= 14: separable max and min of three. This
  // matters: a pixel whose local window only grazes an edge sees too little of it to clear the
  // offset, and must go to the wide window.
  range_max_.resize(block_mean_.size());
  range_min_.resize(block_mean_.size());
  for (int by = 0; by < bh + 2; ++by) {
    const std::int16_t* m = &mean_at(0, by);
    std::int16_t* hi = range_max_.data() + static_cast<std::size_t>(by) * pw;
    std::int16_t* lo = range_min_.data() + static_cast<std::size_t>(by) * pw;
    for (int bx = 1; bx <= bw; ++bx) {
      hi[bx] = std::max(std::max(m[bx - 1], m[bx]), m[bx + 1]);
      lo[bx] = std::min(std::min(m[bx - 1], m[bx]), m[bx + 1]);
    }
  }
  // The wide window's level per cell, centred on the cell.
  const int wide_k =
      std::max(1, (wide_threshold_radius(r, w, h) + kCell * kBlock / 2) / (kCell * kBlock));
  wide_cell_level_.resize(static_cast<std::size_t>(cw) * ch);
  for (int cy = 0; cy < ch; ++cy)
    for (int cx = 0; cx < cw; ++cx) {
      const int x0 = std::max(0, cx - wide_k), x1 = std::min(cw, cx + wide_k + 1);
      const int y0 = std::max(0, cy - wide_k), y1 = std::min(ch, cy + wide_k + 1);
      const std::uint64_t sum =
          integral(x1, y1) - integral(x0, y1) - integral(x1, y0) + integral(x0, y0);
      const int cell_px = kCell * kBlock;
      const int px =
          (std::min(w, x1 * cell_px) - x0 * cell_px) * (std::min(h, y1 * cell_px) - y0 * cell_px);
      wide_cell_level_[static_cast<std::size_t>(cy) * cw + cx] =
          level_of(0, 0.0f, static_cast<float>(static_cast<double>(sum) / px + offset));
    }
  // Per block: the wide level where its neighbourhood is flat, none elsewhere.
  wide_level_.resize(n);
  cell_row_.resize(static_cast<std::size_t>(cw) * kCell);
  for (int by = 0; by < bh; ++by) {
    if (by % kCell == 0) {
      const std::int16_t* cells =
          wide_cell_level_.data() + static_cast<std::size_t>(by / kCell) * cw;
      for (int cx = 0; cx < cw; ++cx)
        std::fill_n(cell_row_.data() + cx * kCell, kCell, cells[cx]);
    }
    const std::int16_t *up_hi = range_max_.data() + static_cast<std::size_t>(by) * pw + 1,
                       *up_lo = range_min_.data() + static_cast<std::size_t>(by) * pw + 1;
    const std::int16_t *mid_hi = up_hi + pw, *mid_lo = up_lo + pw, *down_hi = mid_hi + pw,
                       *down_lo = mid_lo + pw;
    flat_select(up_hi, mid_hi, down_hi, up_lo, mid_lo, down_lo, cell_row_.data(), bw,
                wide_level_.data() + static_cast<std::size_t>(by) * bw);
  }
}

void LocalThreshold::apply(const GreyImageView& image, int r, double offset, double flat_offset,
                           BitImage& out, BitImage* decisive, int decisive_margin) {
  if (image.empty()) throw std::invalid_argument("LocalThreshold: empty image");
  if (r < 1 || r > kMaxThresholdRadius)
    throw std::invalid_argument("LocalThreshold: radius must be in 1.." +
                                std::to_string(kMaxThresholdRadius));
  if (!(std::abs(offset) <= 255.0) || !(std::abs(flat_offset) <= 255.0))
    throw std::invalid_argument("LocalThreshold: offsets must be within +-255 grey levels");
  const int w = image.width, h = image.height;
  out.resize(w, h);
  BitImage& strong = decisive ? *decisive : scratch_decisive_;
  strong.resize(w, h);
  const auto margin = static_cast<std::int16_t>(std::clamp(decisive_margin, 0, 255));
  column_sums_.assign(w, 0);
  // The row's running sum, padded by r + 1 entries before (zeros) and r after (the row total).
  prefix_.assign(static_cast<std::size_t>(w) + 2 * r + 2 + 16, 0);
  std::uint32_t* const prefix = prefix_.data() + r + 1;
  level_.resize(w + 16);  // SIMD reads past the row end stay inside the buffer
  inverse_count_x_.resize(w);
  for (int x = 0; x < w; ++x)
    inverse_count_x_[x] = 1.0f / static_cast<float>(std::min(w, x + r + 1) - std::max(0, x - r));

  wide_row_.resize(static_cast<std::size_t>((w + kBlock - 1) / kBlock) * kBlock + 16);
  wide_levels(image, r, flat_offset);
  // Each block's wide level (or none), spread over the pixels of its row of blocks.
  auto fill_wide_row = [&](int y) {
    const std::int16_t* blocks =
        wide_level_.data() + static_cast<std::size_t>(y / kBlock) * blocks_x_;
    for (int b = 0; b < blocks_x_; ++b)
      std::fill_n(wide_row_.data() + b * kBlock, kBlock, blocks[b]);
  };
  for (int y = 0; y <= std::min(h - 1, r); ++y)
    add_row(column_sums_.data(), image.row(y), w);
  const float off = static_cast<float>(offset);
  for (int y = 0; y < h; ++y) {
    if (y > 0) {
      const bool entering = y + r < h, leaving = y - r - 1 >= 0;
      if (entering && leaving)
        add_and_subtract_rows(column_sums_.data(), image.row(y + r), image.row(y - r - 1), w);
      else if (entering)
        add_row(column_sums_.data(), image.row(y + r), w);
      else if (leaving)
        subtract_row(column_sums_.data(), image.row(y - r - 1), w);
    }
    const int count_y = std::min(h - 1, y + r) - std::max(0, y - r) + 1;
    const float inverse_count_y = 1.0f / static_cast<float>(count_y);
    prefix_sum(column_sums_.data(), w, prefix);
    std::fill_n(prefix + w + 1, r, prefix[w]);
#if defined(__x86_64__) && defined(__GNUC__)
    if (kHasAvx2) {
      if (y % kBlock == 0) fill_wide_row(y);
      threshold_row_avx2(prefix, r, inverse_count_x_.data(), inverse_count_y, off, image.row(y),
                         wide_row_.data(), margin, w, level_.data(), out.row(y), strong.row(y));
      continue;
    }
#endif
    levels(prefix, 0, w, r, inverse_count_x_.data(), inverse_count_y, off, level_.data());
    if (y % kBlock == 0) fill_wide_row(y);
    compare_and_pack(image.row(y), level_.data(), wide_row_.data(), margin, w, out.row(y),
                     strong.row(y));
  }
}

std::size_t LocalThreshold::capacity_bytes() const {
  return column_sums_.capacity() * sizeof(std::uint16_t) +
         prefix_.capacity() * sizeof(std::uint32_t) + inverse_count_x_.capacity() * sizeof(float) +
         level_.capacity() * sizeof(std::int16_t) +

         scratch_decisive_.capacity_bytes() +
         (block_mean_.capacity() + range_max_.capacity() + range_min_.capacity() +
          wide_level_.capacity() + wide_row_.capacity() + wide_cell_level_.capacity()) *
             sizeof(std::int16_t) +
         (row_block_sums_.capacity() + cell_sums_.capacity()) * sizeof(std::uint32_t) +
         cell_integral_.capacity() * sizeof(std::uint64_t) +
         cell_row_.capacity() * sizeof(std::int16_t);
}

}  // namespace papertrack::vision
