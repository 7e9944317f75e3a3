#include "papertrack/camera/video_capture_source.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

#include "papertrack/vision/image_io.hpp"

namespace papertrack::camera {

namespace fs = std::filesystem;

namespace {

// A rate a stream may honestly state; containers without one report 0, some report 1000 or more.
double plausible_rate(double rate_hz) {
  return std::isfinite(rate_hz) && rate_hz > 0 && rate_hz < 1000 ? rate_hz : 0.0;
}

}  // namespace

VideoCaptureSource::VideoCaptureSource(SourceKind kind, std::string location,
                                       const SourceOptions& options)
    : kind_(kind),
      location_(std::move(location)),
      options_(options),
      capture_(std::make_unique<cv::VideoCapture>()),
      pacer_(0.0) {
  if (!(options_.rate_hz >= 0) || !std::isfinite(options_.rate_hz)) {
    throw FrameSourceError(std::string(to_string(kind_)) + ":" + location_ +
                           ": the rate must be finite and >= 0");
  }
}

VideoCaptureSource::~VideoCaptureSource() = default;

std::unique_ptr<VideoCaptureSource> VideoCaptureSource::open_video(const std::string& file,
                                                                   const SourceOptions& options) {
  std::unique_ptr<VideoCaptureSource> source(
      new VideoCaptureSource(SourceKind::kVideo, file, options));
  const std::string spec = "video:" + file;
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (!fs::exists(status)) throw FrameSourceError(spec + ": no such file");
  if (!fs::is_regular_file(status)) throw FrameSourceError(spec + ": not a regular file");
  if (::access(file.c_str(), R_OK) != 0) {
    throw FrameSourceError(spec + ": cannot read: " + std::strerror(errno));
  }
  // FFmpeg only: the other backends (GStreamer, the image-sequence reader) print screens of
  // complaints for files that are not theirs, and FFmpeg reads every common container.
  const int api = cv::videoio_registry::hasBackend(cv::CAP_FFMPEG) ? cv::CAP_FFMPEG : cv::CAP_ANY;
  bool opened = false;
  try {
    opened = source->capture_->open(file, api);
  } catch (const cv::Exception&) {
    opened = false;
  }
  if (!opened) {
    throw FrameSourceError(spec +
                           ": cannot open as a video (not a video file, or a codec "
                           "FFmpeg lacks)");
  }
  source->rate_hz_ = options.rate_hz > 0 ? options.rate_hz
                                         : plausible_rate(source->capture_->get(cv::CAP_PROP_FPS));
  if (options.paced && source->rate_hz_ <= 0) {
    throw FrameSourceError(spec + ": pacing needs a frame rate (the file states none)");
  }
  source->pacer_ = Pacer(source->rate_hz_);
  if (source->options_.camera_id.empty()) {
    source->options_.camera_id = fs::path(file).stem().string();
  }
  return source;
}

std::unique_ptr<VideoCaptureSource> VideoCaptureSource::open_v4l2(const std::string& device,
                                                                  const SourceOptions& options) {
  std::unique_ptr<VideoCaptureSource> source(
      new VideoCaptureSource(SourceKind::kV4l2, device, options));
  const std::string spec = "v4l2:" + device;
  std::error_code ec;
  const fs::file_status status = fs::status(device, ec);
  if (!fs::exists(status)) throw FrameSourceError(spec + ": no such device");
  if (!fs::is_character_file(status)) {
    throw FrameSourceError(spec +
                           ": not a device (a V4L2 camera is a character device, "
                           "/dev/videoN)");
  }
  if (::access(device.c_str(), R_OK | W_OK) != 0) {
    throw FrameSourceError(spec + ": cannot access: " + std::strerror(errno) +
                           (errno == EACCES ? " (is the user in the video group?)" : ""));
  }
  bool opened = false;
  try {
    opened = source->capture_->open(device, cv::CAP_V4L2);
  } catch (const cv::Exception&) {
    opened = false;
  }
  if (!opened) {
    throw FrameSourceError(spec + ": cannot open (busy, or not a V4L2 capture device)");
  }
  cv::VideoCapture& capture = *source->capture_;
  if (options.width_px > 0) capture.set(cv::CAP_PROP_FRAME_WIDTH, options.width_px);
  if (options.height_px > 0) capture.set(cv::CAP_PROP_FRAME_HEIGHT, options.height_px);
  if (options.rate_hz > 0) capture.set(cv::CAP_PROP_FPS, options.rate_hz);
  source->rate_hz_ = plausible_rate(capture.get(cv::CAP_PROP_FPS));
  if (source->options_.camera_id.empty()) {
    source->options_.camera_id = fs::path(device).filename().string();
  }
  return source;
}

std::optional<Frame> VideoCaptureSource::next() {
  const std::string spec = std::string(to_string(kind_)) + ":" + location_;
  cv::Mat raw;
  bool grabbed = false;
  try {
    grabbed = capture_->read(raw) && !raw.empty();
  } catch (const cv::Exception& e) {
    throw FrameSourceError(spec + ": frame " + std::to_string(delivered_) + ": " + e.err);
  }
  const double grabbed_s = steady_clock_s();
  if (!grabbed) {
    if (kind_ == SourceKind::kV4l2) {
      throw FrameSourceError(spec + ": grab failed after " + std::to_string(delivered_) +
                             " frames (device unplugged or stalled?)");
    }
    if (delivered_ == 0) throw FrameSourceError(spec + ": no frame could be decoded");
    return std::nullopt;
  }
  vision::GreyImageResult grey = vision::to_grey8(raw);
  if (!grey.ok()) {
    throw FrameSourceError(spec + ": frame " + std::to_string(delivered_) + ": " + grey.error);
  }
  // to_grey8 passes a grey frame through; the frame must own its pixels.
  if (grey.image.data == raw.data) grey.image = grey.image.clone();
  if (delivered_ == 0) {
    frame_size_ = grey.image.size();
  } else if (grey.image.size() != frame_size_) {
    throw FrameSourceError(spec + ": frame " + std::to_string(delivered_) + " is " +
                           std::to_string(grey.image.cols) + "x" + std::to_string(grey.image.rows) +
                           ", the first was " + std::to_string(frame_size_.width) + "x" +
                           std::to_string(frame_size_.height));
  }

  Frame frame;
  frame.frame_number = delivered_++;
  frame.camera_id = options_.camera_id;
  frame.grey = std::move(grey.image);
  if (kind_ == SourceKind::kVideo) {
    if (options_.paced) pacer_.wait_until_due(frame.frame_number);
    frame.capture_time_s = steady_clock_s();
    const double position_s = capture_->get(cv::CAP_PROP_POS_MSEC) / 1000.0;
    frame.stream_time_s = std::isfinite(position_s) && position_s >= 0 ? position_s
                          : rate_hz_ > 0 ? static_cast<double>(frame.frame_number) / rate_hz_
                                         : 0.0;
  } else {
    // The V4L2 backend reports the buffer's timestamp in ms; drivers stamp buffers on
    // CLOCK_MONOTONIC, which is steady_clock_s(). Anything else (or nothing) gives way to the
    // moment read() returned.
    const double buffer_s = capture_->get(cv::CAP_PROP_POS_MSEC) / 1000.0;
    const bool on_our_clock =
        std::isfinite(buffer_s) && buffer_s <= grabbed_s + 1e-3 && buffer_s > grabbed_s - 1.0;
    frame.capture_time_s = on_our_clock ? buffer_s : grabbed_s;
    frame.stream_time_s = frame.capture_time_s;
  }
  return frame;
}

std::string VideoCaptureSource::describe() const {
  std::string text =
      std::string(to_string(kind_)) + ":" + location_ + " (camera " + options_.camera_id;
  if (rate_hz_ > 0) {
    char rate[32];
    std::snprintf(rate, sizeof rate, ", %g Hz", rate_hz_);
    text += rate;
  }
  if (kind_ == SourceKind::kVideo) {
    const double frames = capture_->get(cv::CAP_PROP_FRAME_COUNT);
    if (std::isfinite(frames) && frames > 0) {
      text += ", " + std::to_string(static_cast<long long>(frames)) + " frames";
    }
    text += options_.paced ? ", paced" : ", unpaced";
  } else {
    text += ", " + std::to_string(static_cast<int>(capture_->get(cv::CAP_PROP_FRAME_WIDTH))) + "x" +
            std::to_string(static_cast<int>(capture_->get(cv::CAP_PROP_FRAME_HEIGHT)));
  }
  return text + ")";
}

}  // namespace papertrack::camera
