#pragma once
// Comparing detections with the ground truth of a synthetic frame.

#include <array>
#include <map>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "papertrack/sim/planar_view.hpp"
#include "papertrack/vision/marker_detector.hpp"

namespace papertrack::testing {

struct DetectionScore {
  int expected = 0;        // markers fully inside the image
  int found_expected = 0;  // of those, detected with the right id
  int wrong_ids = 0;       // detections whose id is not on the sheet
  int wrong_dots = 0;      // dots of a correct id more than `dot_tolerance_px` from the truth
  int wrong_face = 0;
  int dots = 0;
  double dot_rms_px = 0;
  double dot_max_px = 0;
  double center_max_px = 0;
};

/// Scores detections against truth: ids, faces, and every dot's identity and position.
inline DetectionScore score(std::span<const vision::DetectedMarker> found,
                            const std::vector<sim::PlanarMarkerTruth>& truth, markers::Face face,
                            double dot_tolerance_px = 1.0) {
  DetectionScore s;
  std::map<int, const sim::PlanarMarkerTruth*> by_id;
  for (const auto& t : truth) {
    by_id[t.id] = &t;
    if (t.in_image) ++s.expected;
  }
  double sq = 0;
  for (const auto& m : found) {
    const auto it = by_id.find(m.id);
    if (it == by_id.end()) {
      ++s.wrong_ids;
      continue;
    }
    const sim::PlanarMarkerTruth& t = *it->second;
    if (t.in_image) ++s.found_expected;
    if (m.face != face) ++s.wrong_face;
    s.center_max_px = std::max(
        s.center_max_px, std::hypot(m.center_px.x - t.center_px.x, m.center_px.y - t.center_px.y));
    if (m.dot_count != static_cast<int>(t.dots.size())) ++s.wrong_dots;
    for (const auto& d : m.dots()) {
      const sim::PlanarDotTruth* match = nullptr;
      for (const auto& td : t.dots)
        if (td.bar == d.bar && td.index == d.index) match = &td;
      if (!match) {
        ++s.wrong_dots;
        continue;
      }
      const double e =
          std::hypot(d.center_px.x - match->center_px.x, d.center_px.y - match->center_px.y);
      if (e > dot_tolerance_px) ++s.wrong_dots;
      sq += e * e;
      s.dot_max_px = std::max(s.dot_max_px, e);
      ++s.dots;
    }
  }
  s.dot_rms_px = s.dots ? std::sqrt(sq / s.dots) : 0;
  return s;
}

// The image direction of the markers' own axis (bar to bar), averaged over the sheet: each bar's
// dots are centred on the axis whatever their count (markers.md), so the mean of the bottom
// bar's dots minus that of the highest bar with dots points along it.
inline cv::Vec2d marker_axis(const std::vector<sim::PlanarMarkerTruth>& truth) {
  cv::Vec2d sum(0, 0);
  for (const auto& t : truth) {
    std::array<cv::Vec2d, markers::kBarCount> mean{};
    std::array<int, markers::kBarCount> n{};
    for (const auto& d : t.dots)
      mean[d.bar] += cv::Vec2d(d.center_px.x, d.center_px.y), ++n[d.bar];
    const int top = n[0] ? 0 : n[1] ? 1 : 2;
    const cv::Vec2d axis = mean[3] / n[3] - mean[top] / n[top];
    sum += axis / cv::norm(axis);
  }
  return sum / cv::norm(sum);
}

inline std::ostream& operator<<(std::ostream& os, const DetectionScore& s) {
  return os << "expected " << s.expected << ", found " << s.found_expected << ", wrong ids "
            << s.wrong_ids << ", wrong faces " << s.wrong_face << ", wrong dots " << s.wrong_dots
            << ", dot rms " << s.dot_rms_px << " px, max " << s.dot_max_px << " px, centre max "
            << s.center_max_px << " px";
}

}  // namespace papertrack::testing
