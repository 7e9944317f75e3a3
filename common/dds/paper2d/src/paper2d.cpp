#include "papertrack/dds/paper2d.hpp"

#include <algorithm>
#include <bitset>
#include <cmath>

#include "papertrack/dds/sample.hpp"
#include "papertrack/markers/codes.hpp"

namespace papertrack::dds {

Paper2DHeader header_of(const Paper2DMsg& m) {
  return {std::string(text(m.camera_id)),
          m.frame_number,
          m.capture_time_ns,
          static_cast<int>(m.width_px),
          static_cast<int>(m.height_px),
          static_cast<double>(m.detect_duration_ms)};
}

std::string_view to_string(DropReason reason) {
  switch (reason) {
    case DropReason::kUnknownCamera:
      return "unknown_camera";
    case DropReason::kBadImageSize:
      return "bad_image_size";
    case DropReason::kNonFinite:
      return "non_finite";
    case DropReason::kUnknownMarker:
      return "unknown_marker";
    case DropReason::kDuplicateMarker:
      return "duplicate_marker";
    case DropReason::kTooManyDots:
      return "too_many_dots";
    case DropReason::kBadDot:
      return "bad_dot";
    case DropReason::kOutsideImage:
      return "outside_image";
    case DropReason::kBadFace:
      return "bad_face";
    case DropReason::kCount:
      break;
  }
  return "?";
}

std::uint64_t DropCounter::total() const {
  std::uint64_t t = 0;
  for (auto c : counts_)
    t += c;
  return t;
}

std::string DropCounter::summary() const {
  std::string s;
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    if (!counts_[i]) continue;
    if (!s.empty()) s += ' ';
    s += std::string(to_string(static_cast<DropReason>(i))) + "=" + std::to_string(counts_[i]);
  }
  return s.empty() ? "none" : s;
}

Paper2DValidator::Paper2DValidator(markers::SheetLayout layout, std::set<std::string> known_cameras)
    : layout_(std::move(layout)), known_cameras_(known_cameras.begin(), known_cameras.end()) {}

std::optional<DropReason> Paper2DValidator::check(const Paper2DMsg& m) const {
  if (!known_cameras_.empty() && !known_cameras_.contains(text(m.camera_id)))
    return DropReason::kUnknownCamera;
  if (m.width_px == 0 || m.height_px == 0) return DropReason::kBadImageSize;
  const double x_max = m.width_px - 0.5 + kImageMarginPx,
               y_max = m.height_px - 0.5 + kImageMarginPx;
  const double lo = -0.5 - kImageMarginPx;
  auto finite = [](const double* xy) { return std::isfinite(xy[0]) && std::isfinite(xy[1]); };
  auto inside = [&](const double* xy) {
    return xy[0] >= lo && xy[1] >= lo && xy[0] <= x_max && xy[1] <= y_max;
  };
  std::bitset<markers::kIdCount> seen;
  // Non-finite values are checked first over the whole sample: they are the most dangerous.
  for (const auto& mk : elements(m.markers)) {
    if (!std::isfinite(mk.quality) || !finite(mk.center_px)) return DropReason::kNonFinite;
    for (int b = 0; b < markers::kBarCount; ++b)
      if (!finite(mk.bars_px + 2 * b)) return DropReason::kNonFinite;
    for (int k = 0; k < std::min<int>(mk.dot_count, markers::kBarCount * markers::kMaxDotsPerBar);
         ++k)
      if (!std::isfinite(mk.dot_center_px[2 * k]) || !std::isfinite(mk.dot_center_px[2 * k + 1]))
        return DropReason::kNonFinite;
  }
  for (const auto& mk : elements(m.markers)) {
    const markers::PlacedMarker* placed = layout_.find(mk.id);
    if (!placed) return DropReason::kUnknownMarker;
    if (seen[mk.id]) return DropReason::kDuplicateMarker;
    seen[mk.id] = true;
    if (mk.dot_count > placed->code.total_dots()) return DropReason::kTooManyDots;
    if (!inside(mk.center_px)) return DropReason::kOutsideImage;
    const std::int32_t face = wire_value(mk.face);
    if (face != papertrack_msg_FACE_FRONT && face != papertrack_msg_FACE_BACK)
      return DropReason::kBadFace;
    std::bitset<markers::kBarCount * markers::kMaxDotsPerBar> identities;
    for (int k = 0; k < mk.dot_count; ++k) {
      const int bar = mk.dot_bar[k], index = mk.dot_index[k];
      if (bar >= markers::kBarCount || index >= placed->code.counts[bar])
        return DropReason::kBadDot;
      const std::size_t key = bar * std::size_t{markers::kMaxDotsPerBar} + index;
      if (identities[key]) return DropReason::kBadDot;
      identities[key] = true;
      if (!inside(mk.dot_center_px + 2 * k)) return DropReason::kOutsideImage;
    }
  }
  return std::nullopt;
}

bool Paper2DValidator::accept(const Paper2DMsg& m, DropCounter& counter) const {
  const auto reason = check(m);
  if (reason) counter.add(*reason);
  return !reason;
}

}  // namespace papertrack::dds
