#pragma once
// Frames from OpenCV's VideoCapture: a video file (FFmpeg backend) or a V4L2 device (the V4L2
// backend, by path), converted to 8-bit grey by vision::to_grey8. In papertrack::camera_devices
// (make_frame_source.hpp says why it is a library of its own).

#include <memory>
#include <string>

#include "papertrack/camera/frame_source.hpp"
#include "papertrack/camera/pacing.hpp"

namespace cv {
class VideoCapture;
}

namespace papertrack::camera {

class VideoCaptureSource final : public FrameSource {
 public:
  /// A video file. Throws FrameSourceError when the file is missing or not a regular file, when
  /// it cannot be opened as a video (not one, or a codec FFmpeg lacks), or paced without a rate
  /// (neither options.rate_hz nor the file's own).
  static std::unique_ptr<VideoCaptureSource> open_video(const std::string& file,
                                                        const SourceOptions& options = {});
  /// A V4L2 capture device, "/dev/videoN" (or any path to one). Throws FrameSourceError when
  /// the device does not exist, is not a character device, cannot be accessed (with the
  /// system's reason), or the V4L2 backend cannot open it (busy, not a capture device).
  /// options.rate_hz, width_px and height_px are requested from the driver; the driver decides.
  static std::unique_ptr<VideoCaptureSource> open_v4l2(const std::string& device,
                                                       const SourceOptions& options = {});

  /// Video: the next frame; nothing at the end of the file (a frame FFmpeg cannot decode ends
  /// the stream too, as VideoCapture cannot tell the two apart), or an error when not even the
  /// first frame decodes. Device: the next frame; an error when the grab fails (a device never
  /// ends). Also an error when a frame cannot be converted to grey or changes size.
  std::optional<Frame> next() override;
  std::string describe() const override;
  double nominal_rate_hz() const override { return rate_hz_; }

  ~VideoCaptureSource() override;
  VideoCaptureSource(const VideoCaptureSource&) = delete;
  VideoCaptureSource& operator=(const VideoCaptureSource&) = delete;

 private:
  VideoCaptureSource(SourceKind kind, std::string location, const SourceOptions& options);

  SourceKind kind_;
  std::string location_;
  SourceOptions options_;
  std::unique_ptr<cv::VideoCapture> capture_;
  double rate_hz_ = 0.0;
  std::int64_t delivered_ = 0;
  cv::Size frame_size_;
  Pacer pacer_;
};

}  // namespace papertrack::camera
