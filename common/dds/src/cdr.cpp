#include "papertrack/dds/cdr.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_sertype.h>

#include <bit>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace papertrack::dds::detail {
namespace {

// Encapsulation identifiers (DDS-XTypes 7.6.3.1.2), big-endian on the wire.
constexpr std::uint16_t kCdrBe = 0x0000, kCdrLe = 0x0001, kCdr2Be = 0x0006, kCdr2Le = 0x0007,
                        kDCdr2Be = 0x0008, kDCdr2Le = 0x0009;

struct Encoding {
  bool little_endian = true;
  std::uint32_t xcdr_version = 1;
  bool delimited = false;
};

std::optional<Encoding> encoding_of(std::uint16_t identifier) {
  switch (identifier) {
    case kCdrBe:
      return Encoding{false, 1, false};
    case kCdrLe:
      return Encoding{true, 1, false};
    case kCdr2Be:
      return Encoding{false, 2, false};
    case kCdr2Le:
      return Encoding{true, 2, false};
    case kDCdr2Be:
      return Encoding{false, 2, true};
    case kDCdr2Le:
      return Encoding{true, 2, true};
    default:
      return std::nullopt;
  }
}

bool is_appendable(const dds_topic_descriptor_t& descriptor) {
  enum ddsi_sertype_extensibility extensibility = DDSI_SERTYPE_EXT_FINAL;
  return dds_stream_extensibility(descriptor.m_ops, &extensibility) &&
         extensibility == DDSI_SERTYPE_EXT_APPENDABLE;
}

}  // namespace

bool decode_cdr(std::span<const std::uint8_t> bytes, const dds_topic_descriptor_t& descriptor,
                void* sample) {
  constexpr std::size_t kHeader = 4;
  if (bytes.size() < kHeader || bytes.size() > std::numeric_limits<std::uint32_t>::max())
    return false;
  const auto identifier = static_cast<std::uint16_t>(bytes[0] << 8 | bytes[1]);
  const std::optional<Encoding> encoding = encoding_of(identifier);
  // As Cyclone's own reader: the encoding must be the one the type's extensibility uses (plain
  // for final, delimited for appendable), and at least the type's minimum XCDR version.
  if (!encoding || encoding->delimited != is_appendable(descriptor) ||
      encoding->xcdr_version < dds_stream_minimum_xcdr_version(descriptor.m_ops))
    return false;
  const std::size_t padding = bytes[3] & 3u;  // options: bytes of padding at the end
  // No type serializes to nothing, and Cyclone's stream functions take no null buffer.
  if (bytes.size() - kHeader <= padding) return false;
  // Normalisation works in place (byte swaps), on a copy aligned as the stream expects, with
  // slack: Cyclone 0.10.2 swaps a primitive that straddles the end before it finds the data too
  // short, writing up to kNormalizeSlack bytes past it (found by fuzz_paper3d_cdr).
  const auto size = static_cast<std::uint32_t>(bytes.size() - kHeader - padding);
  std::vector<char> data(size + kNormalizeSlack, 0);
  std::memcpy(data.data(), bytes.data() + kHeader, size);
  const bool swap = encoding->little_endian != (std::endian::native == std::endian::little);
  std::uint32_t offset = 0;
  if (dds_stream_normalize_data(data.data(), &offset, size, swap, encoding->xcdr_version,
                                descriptor.m_ops) == nullptr)
    return false;
  dds_istream_t stream;
  dds_istream_init(&stream, size, data.data(), encoding->xcdr_version);
  dds_stream_read(&stream, static_cast<char*>(sample), descriptor.m_ops);
  dds_istream_fini(&stream);
  return true;
}

std::vector<std::uint8_t> encode_cdr(const void* sample, const dds_topic_descriptor_t& descriptor) {
  const bool appendable = is_appendable(descriptor);
  const std::uint32_t xcdr_version = appendable ? 2 : 1;
  dds_ostream_t stream;
  dds_ostream_init(&stream, 0, xcdr_version);
  const bool written =
      dds_stream_write_with_byte_order(&stream, static_cast<const char*>(sample), descriptor.m_ops,
                                       DDSRT_BOSEL_LE) != nullptr;
  // A failed write (a sequence or string past its bound) has released the stream's buffer.
  if (!written)
    throw std::length_error(std::string(descriptor.m_typename) +
                            ": a sequence or string exceeds its bound");
  const std::uint16_t identifier = appendable ? kDCdr2Le : kCdrLe;
  const std::uint32_t padding = (4 - stream.m_index % 4) % 4;
  std::vector<std::uint8_t> out(4 + stream.m_index + padding, 0);
  out[0] = static_cast<std::uint8_t>(identifier >> 8);
  out[1] = static_cast<std::uint8_t>(identifier & 0xff);
  out[3] = static_cast<std::uint8_t>(padding);
  if (stream.m_index > 0) std::memcpy(out.data() + 4, stream.m_buffer, stream.m_index);
  dds_ostream_fini(&stream);
  return out;
}

}  // namespace papertrack::dds::detail
