#pragma once
// Samples as bytes on the wire: the 4-byte encapsulation header (CDR, XCDR2 or delimited XCDR2,
// either byte order) and the serialized sample. from_cdr() runs Cyclone's own deserializer, the
// check and normalisation every reader applies to a received sample (dds_stream_normalize_data,
// then dds_stream_read), so that what a fuzzer or a test feeds it is exactly what a service's
// reader would hand its validator. to_cdr() is the writer's side, for corpora and tests.

#include <dds/dds.h>

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "papertrack/dds/sample.hpp"

namespace papertrack::dds {

namespace detail {
/// Bytes past a sample's end that Cyclone 0.10.2's normalisation may write to when it rejects a
/// short sample (it swaps a primitive straddling the end before checking the length).
inline constexpr std::size_t kNormalizeSlack = 8;
/// Deserializes `bytes` into `sample` (zeroed, of the type `descriptor` describes); false, with
/// `sample` untouched, when the header, a length, a bound or an enumerator is not valid.
bool decode_cdr(std::span<const std::uint8_t> bytes, const dds_topic_descriptor_t& descriptor,
                void* sample);
std::vector<std::uint8_t> encode_cdr(const void* sample, const dds_topic_descriptor_t& descriptor);
}  // namespace detail

/// The sample these wire bytes carry, or nothing when a reader would drop them as malformed.
template <class T>
std::optional<Owned<T>> from_cdr(std::span<const std::uint8_t> bytes) {
  Owned<T> sample;
  if (!detail::decode_cdr(bytes, TopicTraits<T>::descriptor(), sample.get())) return std::nullopt;
  return sample;
}

/// The wire bytes of a sample, little-endian, in the encoding its type's writers use (XCDR1 for a
/// final type, delimited XCDR2 for an appendable one), header included.
template <class T>
std::vector<std::uint8_t> to_cdr(const T& sample) {
  return detail::encode_cdr(&sample, TopicTraits<T>::descriptor());
}

}  // namespace papertrack::dds
