#pragma once
// MarkerDetector: the paper's 2D pipeline (section IV) in one object that owns its working memory.
//
//   grey image -> local threshold (region mean) -> 3x3 median -> run-length regions with a
//   containment tree -> topological identification -> geometric ordering and checks -> markers
//
// One detector per camera: detect() reuses the buffers of the previous call, so after the first
// frame of a given size it does not allocate (except where the second pass deblurs a box larger
// than any before: its spectra's storage grows to it, test_capture_allocations). Not
// thread-safe; use one instance per thread.

#include <array>
#include <memory>
#include <span>
#include <string_view>

#include "papertrack/markers/codes.hpp"
#include "papertrack/markers/marker_geometry.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/vision/image.hpp"

namespace papertrack::vision {

using markers::Face;
using markers::MarkerCode;
using markers::Point2;

struct ThresholdOptions {
  /// Half size r of the (2r+1) x (2r+1) mean window, pixels. 0 picks max(width, height) / 40
  /// (at least 8): the window must span about two marker units of the largest marker so that the
  /// inside of a bar still sees its dark border.
  int radius_px = 0;
  /// A pixel is light when I > mean + offset (grey levels), the mean of the local window...
  double offset = 2.0;
  /// ...or, where that window is flat, I > mean of a wide window + flat_offset. Positive, so that
  /// flat areas with no contrast anywhere come out dark instead of as noise.
  double flat_offset = 8.0;
};

struct DetectorOptions {
  ThresholdOptions threshold;
  bool median = true;  // 3x3 median on the binary image
  /// Pixels further than this (grey levels) from their threshold keep their value through the
  /// median: it removes noise, not a 40 px marker's 2-pixel dots.
  int median_keep_margin = 24;
  int min_marker_area_px = 150;  // A's area, filled, below which a candidate is ignored
  double min_contrast = 16.0;    // grey levels between the mean of A and of its bars
  /// RMS distance, in marker units along the marker's axes, of the dots from the places the bars
  /// predict; a single dot may be off by 1.6 times this. A merged or missing dot is off by a unit.
  double max_dot_residual = 0.4;
  /// Motion blur is measured on at most this many windows of a frame (about 0.3 ms each): a
  /// frame of blurred markers needs a few dozen, a frame of clutter or noise could ask for a
  /// thousand. Boxes beyond the budget are not deblurred.
  int max_blur_windows = 64;
};

struct DetectedDot {
  int bar = 0;    // i, 0..3
  int index = 0;  // j, 0..n_i-1
  Point2 center_px;
};

inline constexpr int kMaxDotsPerMarker = markers::kBarCount * markers::kMaxDotsPerBar;

struct DetectedMarker {
  int id = 0;
  MarkerCode code;
  Face face = Face::kFront;
  Point2 center_px;
  std::array<Point2, markers::kBarCount> bars_px{};
  std::array<DetectedDot, kMaxDotsPerMarker> dot_storage{};
  int dot_count = 0;
  /// 1 for a marker whose dots sit exactly where its geometry predicts, falling towards 0 as the
  /// RMS dot residual approaches DetectorOptions::max_dot_residual.
  double quality = 0.0;

  std::span<const DetectedDot> dots() const { return {dot_storage.data(), std::size_t(dot_count)}; }
};

/// Milliseconds per pipeline stage of the last detect() call.
struct StageTimes {
  double threshold_ms = 0, median_ms = 0, regions_ms = 0, identify_ms = 0, total_ms = 0;
};

/// Why candidates of the last detect() call were turned down: regions with a valid code by
/// topology that failed a geometric or photometric check. For people tuning a set-up.
struct DetectionStats {
  int regions = 0;     // connected regions in the binary image
  int candidates = 0;  // regions whose children and grandchildren form a valid code
  int accepted = 0;
  int too_small = 0;     // filled area below min_marker_area_px
  int bar_order = 0;     // dot counts do not grow from the top bar to the bottom one
  int bar_spacing = 0;   // bar centres not on a line at equal steps
  int bar_shape = 0;     // bars not the 11 x 3 rectangles the frame predicts
  int marker_size = 0;   // marker or bar areas far from the model
  int low_contrast = 0;  // body and bars too alike, or of the wrong polarity
  int dot_place = 0;     // dots away from their predicted places
  int dot_slots = 0;     // a place the code leaves empty is as dark as a dot (a lost dot)
  /// Regions that gave no marker in the first pass and were thresholded again by their own
  /// contrast (blurred markers), and the markers found that way (also counted in `accepted`).
  int second_pass_regions = 0;
  int second_pass_accepted = 0;
  /// Of those, regions that no threshold could read and whose own spectrum showed a linear
  /// motion blur: deconvolved and read again (motion_deblur.hpp), and the markers found that way.
  int deblurred_regions = 0;
  int deblurred_accepted = 0;

  /// Sums the counts of several calls (benches report them per row).
  DetectionStats& operator+=(const DetectionStats& o) {
    regions += o.regions, candidates += o.candidates, accepted += o.accepted;
    too_small += o.too_small, bar_order += o.bar_order, bar_spacing += o.bar_spacing;
    bar_shape += o.bar_shape, marker_size += o.marker_size, low_contrast += o.low_contrast;
    dot_place += o.dot_place, dot_slots += o.dot_slots;
    second_pass_regions += o.second_pass_regions, second_pass_accepted += o.second_pass_accepted;
    deblurred_regions += o.deblurred_regions, deblurred_accepted += o.deblurred_accepted;
    return *this;
  }
};

class MarkerDetector {
 public:
  explicit MarkerDetector(DetectorOptions options = {});
  ~MarkerDetector();
  MarkerDetector(MarkerDetector&&) noexcept;
  MarkerDetector& operator=(MarkerDetector&&) noexcept;

  /// Detects every complete marker in the image. The span stays valid until the next call.
  /// Throws std::invalid_argument on an empty view.
  std::span<const DetectedMarker> detect(const GreyImageView& image);

  const StageTimes& last_times() const;
  const DetectionStats& last_stats() const;
  const DetectorOptions& options() const;
  /// Bytes of working memory held (buffers sized by the largest frame seen).
  std::size_t working_memory_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace papertrack::vision
