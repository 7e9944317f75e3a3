#pragma once
// Generated IDL structs as owned C++ values, and their bounded sequences and strings.
//
// Cyclone's generated C structs own their sequence buffers through dds_alloc; Owned<T> frees them
// (dds_sample_free) when it goes, so a sample built for writing or copied out of a reader leaks
// nothing. Move-only: a deep copy would need the type's descriptor walk, which no caller needs.

#include <dds/dds.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace papertrack::dds {

/// Maps a generated struct to its topic: specialised for every papertrack type in topics.hpp.
///   static const dds_topic_descriptor_t& descriptor();
///   static constexpr const char* kTopicName;
///   static Qos qos();     // the profile its writers and readers use
template <class T>
struct TopicTraits;

template <class T>
class Owned {
 public:
  Owned() { std::memset(&value_, 0, sizeof value_); }
  ~Owned() { release(); }
  Owned(Owned&& other) noexcept {
    std::memcpy(&value_, &other.value_, sizeof value_);
    std::memset(&other.value_, 0, sizeof value_);
  }
  Owned& operator=(Owned&& other) noexcept {
    if (this != &other) {
      release();
      std::memcpy(&value_, &other.value_, sizeof value_);
      std::memset(&other.value_, 0, sizeof value_);
    }
    return *this;
  }
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;

  T& operator*() { return value_; }
  const T& operator*() const { return value_; }
  T* operator->() { return &value_; }
  const T* operator->() const { return &value_; }
  T* get() { return &value_; }
  const T* get() const { return &value_; }

 private:
  void release() {
    dds_sample_free(&value_, &TopicTraits<T>::descriptor(), DDS_FREE_CONTENTS);
    std::memset(&value_, 0, sizeof value_);
  }
  T value_;
};

/// The elements of a generated sequence.
template <class Seq>
auto elements(const Seq& seq) {
  using E = std::remove_pointer_t<decltype(seq._buffer)>;
  return std::span<const E>(seq._buffer, seq._buffer ? seq._length : 0);
}
template <class Seq>
auto elements(Seq& seq) {
  using E = std::remove_pointer_t<decltype(seq._buffer)>;
  return std::span<E>(seq._buffer, seq._buffer ? seq._length : 0);
}

/// Gives a sequence `length` zeroed elements, owned by it (freed by Owned<T>). Frees what it
/// held. Throws std::length_error beyond `bound` (the IDL's bound).
template <class Seq>
auto resize(Seq& seq, std::size_t length, std::size_t bound) {
  using E = std::remove_pointer_t<decltype(seq._buffer)>;
  if (length > bound)
    throw std::length_error("sequence of " + std::to_string(length) +
                            " elements exceeds its bound " + std::to_string(bound));
  if (seq._release && seq._buffer) dds_free(seq._buffer);
  seq._buffer = length ? static_cast<E*>(dds_alloc(length * sizeof(E))) : nullptr;
  seq._length = seq._maximum = static_cast<std::uint32_t>(length);
  seq._release = true;
  return std::span<E>(seq._buffer, length);
}

/// Copies text into a bounded string (char[N + 1]); throws std::length_error when it is too long.
template <std::size_t N>
void assign(char (&field)[N], std::string_view text) {
  if (text.size() >= N)
    throw std::length_error("\"" + std::string(text) + "\" is longer than " +
                            std::to_string(N - 1) + " characters");
  std::memcpy(field, text.data(), text.size());
  std::memset(field + text.size(), 0, N - text.size());
}
/// A bounded string's text (up to its terminator, or its whole length if a sender left none).
template <std::size_t N>
std::string_view text(const char (&field)[N]) {
  return std::string_view(field, ::strnlen(field, N));
}

/// Seconds (library time) and ns (wire time: Cyclone's clock, now_ns() in domain.hpp). to_ns
/// saturates at the ends of int64 (to_seconds of its extremes rounds past them: found by
/// fuzz_paper3d_cdr) and gives 0 for NaN.
inline std::int64_t to_ns(double seconds) {
  const double ns = seconds * 1e9;
  constexpr double kLimit = 9223372036854774784.0;  // the largest double below 2^63
  if (std::isnan(ns)) return 0;
  if (ns >= kLimit) return std::numeric_limits<std::int64_t>::max();
  if (ns <= -kLimit) return std::numeric_limits<std::int64_t>::min();
  return static_cast<std::int64_t>(ns);
}
inline double to_seconds(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

/// The integer a generated enum field holds as received, read without loading it as the enum: a
/// value no enumerator has (a malformed or hostile sample) is undefined behaviour to load.
template <typename Enum>
std::int32_t wire_value(const Enum& field) {
  static_assert(sizeof(Enum) == sizeof(std::int32_t), "IDL enums are 32-bit on the wire");
  std::int32_t value = 0;
  std::memcpy(&value, &field, sizeof value);
  return value;
}

}  // namespace papertrack::dds
