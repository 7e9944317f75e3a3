// dds::from_cdr / to_cdr: the bytes a reader receives become the sample the writer wrote, and
// every malformed variation of them (truncated, a wrong header, a length past the data or past
// its bound, a bad enumerator) is refused without a crash. Domain 140 (docs/dds.md).
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>

#include "papertrack/dds/cdr.hpp"
#include "papertrack/dds/topics.hpp"
#include "support/dds_test.hpp"

namespace papertrack::dds {
namespace {

using namespace std::chrono_literals;

Owned<Paper2DMsg> sample_paper2d(std::size_t markers) {
  Owned<Paper2DMsg> m;
  assign(m->camera_id, "cam3");
  m->frame_number = 77;
  m->capture_time_ns = 123456789;
  m->width_px = 1280;
  m->height_px = 960;
  m->detect_duration_ms = 1.5f;
  auto list = resize(m->markers, markers, kMaxMarkers);
  for (std::size_t i = 0; i < markers; ++i) {
    list[i].id = static_cast<std::uint16_t>(0x1234 + i);
    list[i].face = papertrack_msg_FACE_BACK;
    list[i].quality = 0.75f;
    list[i].center_px[0] = 100.0 + static_cast<double>(i);
    list[i].center_px[1] = 200.0;
    list[i].dot_count = 3;
    for (int k = 0; k < 3; ++k) {
      list[i].dot_bar[k] = static_cast<std::uint8_t>(k);
      list[i].dot_center_px[2 * k] = 10.0 * k;
    }
  }
  return m;
}

void expect_same(const Paper2DMsg& a, const Paper2DMsg& b) {
  EXPECT_EQ(text(a.camera_id), text(b.camera_id));
  EXPECT_EQ(a.frame_number, b.frame_number);
  EXPECT_EQ(a.capture_time_ns, b.capture_time_ns);
  EXPECT_EQ(a.width_px, b.width_px);
  ASSERT_EQ(elements(a.markers).size(), elements(b.markers).size());
  for (std::size_t i = 0; i < elements(a.markers).size(); ++i) {
    const auto &x = elements(a.markers)[i], &y = elements(b.markers)[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.face, y.face);
    EXPECT_EQ(x.dot_count, y.dot_count);
    EXPECT_EQ(0, std::memcmp(x.dot_center_px, y.dot_center_px, sizeof x.dot_center_px));
  }
}

TEST(DdsCdr, RoundTripsASample) {
  const Owned<Paper2DMsg> m = sample_paper2d(5);
  const std::vector<std::uint8_t> bytes = to_cdr(*m);
  const auto back = from_cdr<Paper2DMsg>(bytes);
  ASSERT_TRUE(back.has_value());
  expect_same(*m, **back);
}

TEST(DdsCdr, ReadsWhatARealReaderReceives) {
  testing::TopicLink<Paper2DMsg> link(140);
  ASSERT_TRUE(link.matched());
  const Owned<Paper2DMsg> m = sample_paper2d(4);
  link.writer.write(*m);
  ASSERT_TRUE(link.reader.wait_for_data(5000ms));
  ddsi_serdata* data = nullptr;
  dds_sample_info_t info;
  ASSERT_EQ(dds_takecdr(link.reader.handle(), &data, 1, &info, DDS_ANY_STATE), 1);
  std::vector<std::uint8_t> wire(ddsi_serdata_size(data));
  ddsi_serdata_to_ser(data, 0, wire.size(), wire.data());
  ddsi_serdata_unref(data);
  EXPECT_EQ(wire, to_cdr(*m));  // the writer's encoding, byte for byte
  const auto back = from_cdr<Paper2DMsg>(wire);
  ASSERT_TRUE(back.has_value());
  expect_same(*m, **back);
}

TEST(DdsCdr, RefusesEveryTruncationAndABadHeader) {
  const std::vector<std::uint8_t> bytes = to_cdr(*sample_paper2d(3));
  for (std::size_t n = 0; n < bytes.size() - 4; ++n)  // the last bytes may be padding
    EXPECT_FALSE(from_cdr<Paper2DMsg>(std::span(bytes.data(), n)).has_value()) << n << " bytes";
  // A header with nothing after it but its padding (found by fuzz_paper2d_cdr).
  const std::uint8_t padding_only[] = {0x00, 0x00, 0xba, 0xba, 0xba, 0x2e};
  EXPECT_FALSE(from_cdr<Paper2DMsg>(padding_only).has_value());
  std::vector<std::uint8_t> bad = bytes;
  bad[1] = 0x42;  // no such encapsulation
  EXPECT_FALSE(from_cdr<Paper2DMsg>(bad).has_value());
  bad = bytes;
  bad[1] = 0x09;  // delimited XCDR2 where the type's writers use plain CDR (or the reverse)
  if (bytes[1] == 0x09) bad[1] = 0x01;
  EXPECT_FALSE(from_cdr<Paper2DMsg>(bad).has_value());
}

// Where the marker sequence's length field lies: before the first marker's id (0x1234,
// little-endian), right before it (XCDR1) or before the element's DHEADER (delimited XCDR2, the
// encoding of appendable types). `id_at` gets the first id's offset.
std::size_t length_offset(const std::vector<std::uint8_t>& bytes, std::uint32_t length,
                          std::size_t* id_at = nullptr) {
  for (std::size_t i = 0; i + 10 <= bytes.size(); ++i) {
    std::uint32_t v;
    std::memcpy(&v, bytes.data() + i, 4);
    if (v != length) continue;
    for (std::size_t gap : {4u, 8u}) {
      if (bytes[i + gap] == 0x34 && bytes[i + gap + 1] == 0x12) {
        if (id_at) *id_at = i + gap;
        return i;
      }
    }
  }
  return bytes.size();
}

// The sequence of `markers` markers with one more appended (a copy of the last), its length and,
// in delimited XCDR2, the sample's and the sequence's DHEADERs grown to match: well formed but for
// the bound, when `markers` is the bound.
std::vector<std::uint8_t> with_one_more_marker(std::size_t markers) {
  const std::vector<std::uint8_t> full = to_cdr(*sample_paper2d(markers)),
                                  less = to_cdr(*sample_paper2d(markers - 1));
  const std::size_t stride = (full.size() - full[3]) - (less.size() - less[3]);
  std::vector<std::uint8_t> out(full.begin(), full.end() - full[3]);  // without its padding
  out.insert(out.end(), out.end() - static_cast<long>(stride), out.end());
  out[3] = 0;
  const std::size_t at = length_offset(out, static_cast<std::uint32_t>(markers));
  EXPECT_LT(at, out.size());
  if (at >= out.size()) return out;
  auto grow = [&](std::size_t offset, std::size_t by) {
    std::uint32_t v;
    std::memcpy(&v, out.data() + offset, 4);
    v += static_cast<std::uint32_t>(by);
    std::memcpy(out.data() + offset, &v, 4);
  };
  grow(at, 1);
  if (out[1] == 0x09) {  // D_CDR2_LE: DHEADER of the sample, then of the sequence before its length
    grow(4, stride);
    grow(at - 4, stride);
  }
  return out;
}

TEST(DdsCdr, RefusesLengthsPastTheDataOrTheBound) {
  std::vector<std::uint8_t> bytes = to_cdr(*sample_paper2d(3));
  const std::size_t at = length_offset(bytes, 3);
  ASSERT_LT(at, bytes.size());
  for (std::uint32_t length : {4u, 1000u, 0xffffffffu}) {
    std::vector<std::uint8_t> bad = bytes;
    std::memcpy(bad.data() + at, &length, 4);
    EXPECT_FALSE(from_cdr<Paper2DMsg>(bad).has_value()) << length;
  }
  // A sequence longer than its IDL bound, with all its data: a reader must refuse it too.
  Owned<Paper2DMsg> big = sample_paper2d(3);
  auto& seq = big->markers;
  auto* buffer = static_cast<papertrack_msg_Marker2D*>(
      dds_alloc((kMaxMarkers + 1) * sizeof(papertrack_msg_Marker2D)));
  std::memcpy(buffer, seq._buffer, 3 * sizeof(papertrack_msg_Marker2D));
  for (std::size_t i = 3; i <= kMaxMarkers; ++i)
    buffer[i] = seq._buffer[0];
  dds_free(seq._buffer);
  seq._buffer = buffer;
  seq._length = seq._maximum = kMaxMarkers + 1;
  EXPECT_THROW(to_cdr(*big), std::length_error);  // a writer refuses it
  // And the bytes of one made by hand; the same construction one below the bound is read.
  EXPECT_FALSE(from_cdr<Paper2DMsg>(with_one_more_marker(kMaxMarkers)).has_value());
  const auto within = from_cdr<Paper2DMsg>(with_one_more_marker(kMaxMarkers - 1));
  ASSERT_TRUE(within.has_value());
  EXPECT_EQ(elements((*within)->markers).size(), kMaxMarkers);
}

// A bounded string longer than its bound (the key, camera_id, is the first field: its length
// then its characters with a terminating NUL).
TEST(DdsCdr, RefusesAStringPastItsBound) {
  const std::vector<std::uint8_t> bytes = to_cdr(*sample_paper2d(1));
  // The key's length, 5 ("cam3" and its NUL), after the sample's DHEADER in delimited XCDR2.
  const std::size_t at = bytes[1] == 0x09 ? 8 : 4;
  std::uint32_t length;
  std::memcpy(&length, bytes.data() + at, 4);
  ASSERT_EQ(length, 5u);
  for (std::uint32_t longer : {64u, 65u, 200u}) {  // 64: 63 characters, the bound, and its NUL
    std::vector<std::uint8_t> bad(bytes.begin(), bytes.begin() + static_cast<long>(at));
    const std::size_t string_at = bad.size();
    bad.insert(bad.end(), {0, 0, 0, 0});
    std::memcpy(bad.data() + string_at, &longer, 4);
    bad.insert(bad.end(), longer - 1, 'a');
    bad.push_back(0);
    while (bad.size() % 4 != 0)
      bad.push_back(0);
    // The rest of the sample after the original string (4 + 5 bytes, padded to 12).
    const std::size_t grown = bad.size() - string_at - 12;
    bad.insert(bad.end(), bytes.begin() + static_cast<long>(at + 12), bytes.end());
    if (at == 8) {  // the sample's DHEADER counts the longer string
      std::uint32_t dheader;
      std::memcpy(&dheader, bad.data() + 4, 4);
      dheader += static_cast<std::uint32_t>(grown);
      std::memcpy(bad.data() + 4, &dheader, 4);
    }
    EXPECT_EQ(from_cdr<Paper2DMsg>(bad).has_value(), longer == 64) << longer;
  }
}

// What from_cdr's slack rests on: Cyclone's normalisation of a short, byte-swapped sample writes
// past its end (found by fuzz_paper3d_cdr, tests/fuzz/corpus/paper3d_cdr/regression-normalize-*),
// but no further than detail::kNormalizeSlack. Every short big-endian Paper3D and Paper2D prefix.
TEST(DdsCdr, NormalisationStaysWithinTheSlack) {
  const std::vector<std::uint8_t> paper2d = to_cdr(*sample_paper2d(2)), zeros(paper2d.size(), 0);
  std::size_t worst = 0;
  for (const std::vector<std::uint8_t>* sample : {&paper2d, &zeros})
    for (const dds_topic_descriptor_t* type :
         {&papertrack_msg_Paper3D_desc, &papertrack_msg_Paper2D_desc}) {
      for (std::uint32_t xcdr_version : {1u, 2u}) {
        for (std::size_t n = 1; n < 200; ++n) {
          // The sample's first n bytes read as big-endian: every length and value swapped.
          constexpr std::size_t kGuard = 32;
          std::vector<char> data(n + kGuard, static_cast<char>(0xA5));
          std::memcpy(data.data(), sample->data() + 4, std::min(n, sample->size() - 4));
          if (sample == &zeros && n >= 4)  // a big-endian DHEADER that claims the rest
            for (int b = 0; b < 4; ++b)
              data[static_cast<std::size_t>(b)] = static_cast<char>((n - 4) >> (8 * (3 - b)));
          std::uint32_t offset = 0;
          const std::uint32_t* end = dds_stream_normalize_data(
              data.data(), &offset, static_cast<std::uint32_t>(n), true, xcdr_version, type->m_ops);
          (void)end;  // accepted or refused, the bytes past n are what is checked
          std::size_t written = 0;
          for (std::size_t i = n; i < data.size(); ++i)
            if (data[i] != static_cast<char>(0xA5)) written = i - n + 1;
          EXPECT_LE(written, detail::kNormalizeSlack)
              << n << " bytes of " << type->m_typename << ", XCDR" << xcdr_version;
          worst = std::max(worst, written);
        }
      }
    }
  std::printf("normalisation wrote up to %zu bytes past the data\n", worst);
  // And the input that found it decodes to nothing, within the slack.
  const std::uint8_t found[] = {0x00, 0x06, 0x00, 0x09, 0x00, 0x00, 0x00,
                                0x00, 0x00, 0x09, 0x00, 0x00, 0x00};
  EXPECT_FALSE(from_cdr<Paper3DMsg>(found).has_value());
}

TEST(DdsCdr, RefusesAnUnknownEnumerator) {
  std::vector<std::uint8_t> bytes = to_cdr(*sample_paper2d(1));
  std::size_t id_at = 0;
  ASSERT_LT(length_offset(bytes, 1, &id_at), bytes.size());
  // Marker2D: id (2 bytes), padding to 4, face (4 bytes).
  const std::uint32_t face = 77;
  std::memcpy(bytes.data() + id_at + 4, &face, 4);
  EXPECT_FALSE(from_cdr<Paper2DMsg>(bytes).has_value());
}

// Wire times of a received sample go back out (a Paper3D's frames, re-published): the ends of
// int64 survive the round trip through seconds (found by fuzz_paper3d_cdr).
TEST(DdsWireValues, NanosecondsSaturate) {
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max(),
                         kMin = std::numeric_limits<std::int64_t>::min();
  EXPECT_EQ(to_ns(to_seconds(kMax)), kMax);
  EXPECT_EQ(to_ns(to_seconds(kMin)), kMin);
  EXPECT_EQ(to_ns(std::numeric_limits<double>::infinity()), kMax);
  EXPECT_EQ(to_ns(std::numeric_limits<double>::quiet_NaN()), 0);
  EXPECT_EQ(to_ns(1.5), 1'500'000'000);
  EXPECT_EQ(to_ns(-2.0), -2'000'000'000);
}

}  // namespace
}  // namespace papertrack::dds
