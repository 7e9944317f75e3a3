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

// Word of the pixel row `row` extended by replication: bit 64 * n + k for words before the first
// or after the last take the edge pixel's value.
struct RowReader {
  const Word* words;
  int count;        // words per row
  Word last_mask;   // valid bits of the last word
  int last_bit;     // index of the last pixel within the last word

  Word at(int i) const {
    if (i < count - 1) return words[i];
    if (i == count - 1) {
      const Word edge = (words[i] >> last_bit) & 1u;
      return (words[i] & last_mask) | (edge ? ~last_mask : 0);
    }
    const Word edge = (words[count - 1] >> last_bit) & 1u;
    return edge ? ~Word{0} : 0;
  }
  Word before_first() const { return (words[0] & 1u) ? ~Word{0} : 0; }
};

PAPERTRACK_HOT_LOOP
void median_row(const RowReader& above, const RowReader& mid, const RowReader& below, Word* out) {
  const int n = mid.count;
  // Vertical counts of the previous, current and next word.
  TwoBit prev = count3(above.before_first(), mid.before_first(), below.before_first());
  TwoBit cur = count3(above.at(0), mid.at(0), below.at(0));
  for (int i = 0; i < n; ++i) {
    const TwoBit next = count3(above.at(i + 1), mid.at(i + 1), below.at(i + 1));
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

void median3x3(const BitImage& in, BitImage& out, const BitImage* keep) {
  const int w = in.width(), h = in.height();
  out.resize(w, h);
  if (w == 0 || h == 0) return;
  const int n = in.words_per_row();
  const Word mask = in.last_word_mask();
  const int last_bit = (w - 1) & 63;
  auto reader = [&](int y) { return RowReader{in.row(std::clamp(y, 0, h - 1)), n, mask, last_bit}; };
  for (int y = 0; y < h; ++y) {
    Word* o = out.row(y);
    median_row(reader(y - 1), reader(y), reader(y + 1), o);
    if (keep) {
      const Word *k = keep->row(y), *src = in.row(y);
      for (int i = 0; i < n; ++i) o[i] = (src[i] & k[i]) | (o[i] & ~k[i]);
    }
    o[n - 1] &= mask;
  }
}

}  // namespace papertrack::vision
