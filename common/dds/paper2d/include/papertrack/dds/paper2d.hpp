#pragma once
// Library papertrack::dds_paper2d: a received Paper2D's header, and the checks every sample passes
// before use. A Paper2D from a faulty or foreign writer is dropped and counted, never trusted (it
// would reach the estimation as NaN or as dots of a marker the sheet lacks). Converting the
// markers: convert_detections.hpp (from the detector) and convert_observations.hpp (to the
// tracker's marker pixels).

#include <array>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>

#include "papertrack/dds/topics.hpp"
#include "papertrack/markers/sheet_layout.hpp"

namespace papertrack::dds {

struct Paper2DHeader {
  std::string camera_id;
  std::uint64_t frame_number = 0;
  std::int64_t capture_time_ns = 0;
  int width_px = 0;
  int height_px = 0;
  double detect_duration_ms = 0.0;
};
Paper2DHeader header_of(const Paper2DMsg& message);

enum class DropReason {
  kUnknownCamera,    // a camera id the receiver has no calibration for
  kBadImageSize,     // width or height 0
  kNonFinite,        // NaN or infinity in a centre or the quality
  kUnknownMarker,    // an id the sheet layout does not have
  kDuplicateMarker,  // one id twice in a frame
  kTooManyDots,      // more dots than the marker's code has
  kBadDot,           // a dot identity (bar, index) the marker does not have, or twice
  kOutsideImage,     // a centre far outside the image
  kBadFace,          // a face value no enumerator has
  kCount
};
std::string_view to_string(DropReason reason);

/// How many samples were dropped, by reason. Not thread-safe (one per waitset loop).
class DropCounter {
 public:
  void add(DropReason reason) { ++counts_[static_cast<std::size_t>(reason)]; }
  std::uint64_t count(DropReason reason) const { return counts_[static_cast<std::size_t>(reason)]; }
  std::uint64_t total() const;
  /// "unknown_marker=2 non_finite=1", or "none".
  std::string summary() const;

 private:
  std::array<std::uint64_t, static_cast<std::size_t>(DropReason::kCount)> counts_{};
};

class Paper2DValidator {
 public:
  /// Checks against the layout; with `known_cameras` non-empty, other camera ids are dropped.
  explicit Paper2DValidator(markers::SheetLayout layout, std::set<std::string> known_cameras = {});

  /// Why the sample must be dropped; nothing when it is sound.
  std::optional<DropReason> check(const Paper2DMsg& message) const;
  /// check(), counting a drop in `counter`; true when the sample may be used.
  bool accept(const Paper2DMsg& message, DropCounter& counter) const;

  /// Centres may lie this far outside the image (pixels) before the sample is dropped.
  static constexpr double kImageMarginPx = 2.0;

  const markers::SheetLayout& layout() const { return layout_; }

 private:
  markers::SheetLayout layout_;
  std::set<std::string, std::less<>> known_cameras_;
};

}  // namespace papertrack::dds
