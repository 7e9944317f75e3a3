#pragma once
// Opening a camera source from its spec (frame_source.hpp): what `papertrack-capture --source`
// takes. In papertrack::camera_devices, with the video and V4L2 sources: link that library (and
// with it OpenCV's videoio, FFmpeg and GStreamer, some 220 shared libraries that cost about half a
// second at process start) only in the programs that open real sources.

#include <memory>
#include <string_view>

#include "papertrack/camera/frame_source.hpp"

namespace papertrack::camera {

/// Opens the source a spec names: dir: (ImageFolderSource), video: and v4l2:
/// (VideoCaptureSource). Throws FrameSourceError when it cannot (see the sources' constructors),
/// for a malformed spec (parse_source_spec), and for "synthetic", which only papertrack::sim can
/// make (sim::SyntheticCameraSource).
std::unique_ptr<FrameSource> make_frame_source(std::string_view spec,
                                               const SourceOptions& options = {});

}  // namespace papertrack::camera
