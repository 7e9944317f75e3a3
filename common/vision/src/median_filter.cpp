#include "papertrack/vision/median_filter.hpp"

#include <algorithm>
#include <cstdint>

#include "simd.hpp"

namespace papertrack::vision {
namespace {

using Word = std::uint64_t;

struct TwoBit {
  Word lo, hi;  // per-bit 2-bit counters
};

// Number of set bits among three words, per bit position (0..3).
inline TwoBit count3(Word a, Word b, Word c) {
  const Word ab = a ^ b;
  return {ab ^ c, (a & b) | (c & ab)};
}

// Copies a row into padded[1 .. n], with the padding bits of the last word and the words
// padded[0] and padded[n + 1] set to the edge pixels' values: borders replicate.
void pad_row(const Word* row, int n, Word last_mask, int last_bit, Word* padded) {
  std::copy_n(row, n, padded + 1);
  const Word right = ((row[n - 1] >> last_bit) & 1u) ? ~Word{0} : 0;
  padded[n] = (padded[n] & last_mask) | (right & ~last_mask);
  padded[n + 1] = right;
  padded[0] = (row[0] & 1u) ? ~Word{0} : 0;
}

PAPERTRACK_HOT_LOOP
void median_row(const Word* above, const Word* mid, const Word* below, int n, Word* out) {
  // Vertical counts of the previous, current and next word (inputs padded by one word each side).
  TwoBit prev = count3(above[0], mid[0], below[0]);
  TwoBit cur = count3(above[1], mid[1], below[1]);
  for (int i = 0; i < n; ++i) {
    const TwoBit next = count3(above[i + 2], mid[i + 2], below[i + 2]);
    // Counts of the left (x-1) and right (x+1) neighbours, shifted into place.
    const TwoBit left = {(cur.lo << 1) | (prev.lo >> 63), (cur.hi << 1) | (prev.hi >> 63)};
    const TwoBit right = {(cur.lo >> 1) | (next.lo << 63), (cur.hi >> 1) | (next.hi << 63)};
    // total = (left + cur + right) as 2-bit numbers = u + 2 w, u = sum of low bits, w = of high.
    const TwoBit u = count3(left.lo, cur.lo, right.lo);
    const TwoBit w = count3(left.hi, cur.hi, right.hi);
    // total = u.lo + 2 (u.hi + w.lo) + 4 w.hi; m = u.hi + w.lo in 0..2.
    const Word m_lo = u.hi ^ w.lo, m_hi = u.hi & w.lo;
    // total >= 5  <=>  (m_hi + w.hi) >= 2, or == 1 with (m_lo | u.lo).
    out[i] = (m_hi & w.hi) | ((m_hi ^ w.hi) & (m_lo | u.lo));
    prev = cur;
    cur = next;
  }
}

}  // namespace

void MedianFilter::apply(const BitImage& in, BitImage& out, const BitImage* keep) {
  const int w = in.width(), h = in.height();
  out.resize(w, h);
  if (w == 0 || h == 0) return;
  const int n = in.words_per_row();
  const Word mask = in.last_word_mask();
  const int last_bit = (w - 1) & 63;
  // Three padded rows in a ring: above, current, below.
  rows_.resize(3 * static_cast<std::size_t>(n + 2));
  Word* rows[3] = {rows_.data(), rows_.data() + (n + 2), rows_.data() + 2 * (n + 2)};
  auto load = [&](Word* dst, int y) {
    pad_row(in.row(std::clamp(y, 0, h - 1)), n, mask, last_bit, dst);
  };
  load(rows[0], -1);
  load(rows[1], 0);
  for (int y = 0; y < h; ++y) {
    load(rows[2], y + 1);
    Word* o = out.row(y);
    median_row(rows[0], rows[1], rows[2], n, o);
    if (keep) {
      const Word *k = keep->row(y), *src = in.row(y);
      for (int i = 0; i < n; ++i)
        o[i] = (src[i] & k[i]) | (o[i] & ~k[i]);
    }
    o[n - 1] &= mask;
    std::swap(rows[0], rows[1]);
    std::swap(rows[1], rows[2]);
  }
}

}  // namespace papertrack::vision
