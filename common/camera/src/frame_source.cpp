#include "papertrack/camera/frame_source.hpp"

#include <chrono>

namespace papertrack::camera {

FrameSource::~FrameSource() = default;

double steady_clock_s() {
  using namespace std::chrono;
  return duration_cast<duration<double>>(steady_clock::now().time_since_epoch()).count();
}

std::string_view to_string(SourceKind kind) {
  switch (kind) {
    case SourceKind::kSynthetic:
      return "synthetic";
    case SourceKind::kFolder:
      return "dir";
    case SourceKind::kVideo:
      return "video";
    case SourceKind::kV4l2:
      return "v4l2";
  }
  return "?";
}

namespace {

constexpr std::string_view kExpected =
    "expected synthetic, dir:FOLDER, dir:GLOB, video:FILE, v4l2:/dev/videoN or v4l2:N";

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

}  // namespace

SourceSpec parse_source_spec(std::string_view spec) {
  const std::size_t colon = spec.find(':');
  const std::string_view prefix = spec.substr(0, colon);
  const std::string_view rest = colon == std::string_view::npos ? "" : spec.substr(colon + 1);
  if (prefix == "synthetic") return {SourceKind::kSynthetic, std::string(rest)};
  for (SourceKind kind : {SourceKind::kFolder, SourceKind::kVideo, SourceKind::kV4l2}) {
    if (prefix != to_string(kind)) continue;
    if (rest.empty()) {
      throw FrameSourceError(std::string(spec) + ": needs a " +
                             (kind == SourceKind::kFolder  ? "folder or a glob pattern"
                              : kind == SourceKind::kVideo ? "video file"
                                                           : "device (/dev/videoN or N)") +
                             " after the colon");
    }
    if (kind == SourceKind::kV4l2 && all_digits(rest)) {
      if (rest.size() > 4) throw FrameSourceError(std::string(spec) + ": device index too large");
      return {kind, "/dev/video" + std::to_string(std::stoi(std::string(rest)))};
    }
    return {kind, std::string(rest)};
  }
  throw FrameSourceError("unknown camera source '" + std::string(spec) + "' (" +
                         std::string(kExpected) + ")");
}

}  // namespace papertrack::camera
