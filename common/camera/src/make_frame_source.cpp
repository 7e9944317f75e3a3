#include "papertrack/camera/make_frame_source.hpp"

#include <string>

#include "papertrack/camera/image_folder_source.hpp"
#include "papertrack/camera/video_capture_source.hpp"

namespace papertrack::camera {

std::unique_ptr<FrameSource> make_frame_source(std::string_view spec,
                                               const SourceOptions& options) {
  const SourceSpec parsed = parse_source_spec(spec);
  switch (parsed.kind) {
    case SourceKind::kFolder:
      return std::make_unique<ImageFolderSource>(parsed.location, options);
    case SourceKind::kVideo:
      return VideoCaptureSource::open_video(parsed.location, options);
    case SourceKind::kV4l2:
      return VideoCaptureSource::open_v4l2(parsed.location, options);
    case SourceKind::kSynthetic:
      break;
  }
  throw FrameSourceError(std::string(spec) +
                         ": the synthetic camera renders the simulated world; it is made by "
                         "papertrack::sim (sim::SyntheticCameraSource), not make_frame_source");
}

}  // namespace papertrack::camera
