#pragma once
// A bit-packed binary image: one bit per pixel, 64 pixels per word, least significant bit first
// (pixel x of a row is bit x % 64 of word x / 64). A set bit is a light pixel.
//
// Packing lets the median filter and the run extraction work on 64 pixels per instruction; a
// 1280 x 960 frame is 150 KiB instead of 1.2 MiB.

#include <cstdint>
#include <vector>

namespace papertrack::vision {

class BitImage {
 public:
  /// Resizes for a width x height image; keeps the allocation when it is large enough.
  void resize(int width, int height) {
    width_ = width;
    height_ = height;
    words_per_row_ = (width + 63) / 64;
    words_.resize(static_cast<std::size_t>(words_per_row_) * height);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  int words_per_row() const { return words_per_row_; }

  std::uint64_t* row(int y) { return words_.data() + static_cast<std::size_t>(y) * words_per_row_; }
  const std::uint64_t* row(int y) const {
    return words_.data() + static_cast<std::size_t>(y) * words_per_row_;
  }
  bool get(int x, int y) const { return (row(y)[x >> 6] >> (x & 63)) & 1u; }
  void set(int x, int y, bool light) {
    const std::uint64_t bit = std::uint64_t{1} << (x & 63);
    if (light)
      row(y)[x >> 6] |= bit;
    else
      row(y)[x >> 6] &= ~bit;
  }
  /// Bits past the last pixel of a row are undefined unless an operation says otherwise.
  std::uint64_t last_word_mask() const {
    const int used = width_ - 64 * (words_per_row_ - 1);
    return used == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << used) - 1;
  }
  std::size_t capacity_bytes() const { return words_.capacity() * sizeof(std::uint64_t); }

 private:
  int width_ = 0;
  int height_ = 0;
  int words_per_row_ = 0;
  std::vector<std::uint64_t> words_;
};

}  // namespace papertrack::vision
