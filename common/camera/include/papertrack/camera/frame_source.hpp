#pragma once
// Where a camera's frames come from: one interface for the capture service, whatever
// the source: an image folder or glob (dir:, image_folder_source.hpp), a video file (video:) or a
// V4L2 device (v4l2:) (video_capture_source.hpp), or the synthetic camera (synthetic), which
// renders the simulated world and lives in papertrack::sim (sim/synthetic_camera.hpp) because
// this library knows nothing of the world. make_frame_source.hpp opens a source from its spec.
// docs/sim.md, "Camera sources".

#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace papertrack::camera {

/// One grabbed frame.
struct Frame {
  cv::Mat grey;  // CV_8UC1, continuous, owned by the frame (never overwritten by the source)
  /// Position in the stream from 0: the file's index in a folder's sorted list (a skipped file
  /// leaves a gap, so frame k is still file k), the frame's index in a video, the count of
  /// frames grabbed from a device, the rendered frame's index for the synthetic camera.
  std::int64_t frame_number = 0;
  /// When the frame was captured, seconds on steady_clock_s(): the moment a folder or video
  /// frame is delivered (after pacing), a device's buffer timestamp when it is on that clock
  /// (otherwise the moment grab() returned), the end of a synthetic render (its read-out).
  double capture_time_s = 0.0;
  /// Time within the stream, seconds: frame_number / rate for a folder (0 without a rate), the
  /// video's own position, the simulated time of a synthetic frame, capture_time_s for a device.
  /// Pairs frames with ground truth; capture_time_s is for latency.
  double stream_time_s = 0.0;
  std::string camera_id;
};

/// A source that cannot deliver: bad spec, missing folder or file, empty folder, no match, a
/// device that cannot be opened or stops, an unreadable frame (when told to stop on one). The
/// message is one line and starts with the source's spec, e.g. "dir:/data/cam0: no such folder".
class FrameSourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class FrameSource {
 public:
  virtual ~FrameSource();
  /// The next frame, blocking until it is due (paced sources) or grabbed (devices); nothing at
  /// the end of the stream. Throws FrameSourceError with a one-line reason on failure.
  virtual std::optional<Frame> next() = 0;
  /// What this source is, one line: its spec and what it found, e.g.
  /// "dir:/data/cam0 (120 images, 15 Hz, paced)".
  virtual std::string describe() const = 0;
  /// The rate the frames are meant to come at, Hz; 0 when the source does not say.
  virtual double nominal_rate_hz() const = 0;

 protected:
  FrameSource() = default;
  FrameSource(const FrameSource&) = default;
  FrameSource& operator=(const FrameSource&) = default;
};

/// Seconds on std::chrono::steady_clock (CLOCK_MONOTONIC on Linux: one clock for every process
/// of the host, never stepped).
double steady_clock_s();

/// What to do with a file of a folder that cannot be read as an image (or whose size differs from
/// the first frame's: a camera's frames have one size).
enum class OnUnreadableFrame {
  kSkip,  // warn (SourceOptions::warn), count it (ImageFolderSource::skipped_frames) and go on
  kStop,  // throw FrameSourceError naming the file
};

/// How a source delivers frames. Each source uses the fields that apply to it.
struct SourceOptions {
  /// Frame::camera_id. Empty: the folder's name (dir:PATH), the name of the folder holding the
  /// glob's files, the video file's stem, the device's name ("video0").
  std::string camera_id;
  /// Folder: the nominal rate (0: unknown). Video: replaces the rate the file states. Device: the
  /// rate requested from the driver (0: the driver's).
  double rate_hz = 0.0;
  /// Folder and video: deliver frame k no earlier than k / rate after the first (real-time
  /// playback, Pacer); needs a rate. false: as fast as next() is called. Devices pace themselves.
  bool paced = false;
  /// Folder: what an unreadable file does. The default skips: a capture service keeps running.
  OnUnreadableFrame on_unreadable = OnUnreadableFrame::kSkip;
  /// Where a skipped file's warning (one line, no newline) goes; empty: std::cerr with a newline.
  std::function<void(const std::string&)> warn;
  /// Device: the image size requested from the driver (0: the driver's).
  int width_px = 0;
  int height_px = 0;
};

enum class SourceKind { kSynthetic, kFolder, kVideo, kV4l2 };
/// "synthetic", "dir", "video", "v4l2": the spec's prefix.
std::string_view to_string(SourceKind kind);

/// A parsed source spec: the kind and what follows the colon.
struct SourceSpec {
  SourceKind kind = SourceKind::kFolder;
  /// dir: the folder or glob pattern; video: the file; v4l2: the device path ("/dev/video2";
  /// an index N is turned into /dev/videoN); synthetic: whatever follows "synthetic:" (empty
  /// for plain "synthetic"), for the program that makes the synthetic source to interpret.
  std::string location;
};

/// Parses "synthetic[:ARG]", "dir:PATH" (a folder, or a glob pattern when PATH holds * ? or [),
/// "video:FILE", "v4l2:/dev/videoN" or "v4l2:N". Throws FrameSourceError for an unknown kind or
/// an empty location.
SourceSpec parse_source_spec(std::string_view spec);

}  // namespace papertrack::camera
