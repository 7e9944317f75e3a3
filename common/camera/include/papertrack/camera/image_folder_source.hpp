#pragma once
// Frames from image files: every image of a folder, or the files a glob pattern matches, in
// natural name order ("f2.png" before "f10.png"), each read into 8-bit grey by
// vision::read_grey_image (colour and 16-bit images are converted).

#include <filesystem>
#include <string>
#include <vector>

#include "papertrack/camera/frame_source.hpp"
#include "papertrack/camera/pacing.hpp"

namespace papertrack::camera {

/// File name extensions a folder's images are taken from (lower case; matched case-insensitively).
/// A glob pattern takes every regular file it matches, whatever its name.
const std::vector<std::string>& image_file_extensions();

class ImageFolderSource final : public FrameSource {
 public:
  /// `folder_or_pattern`: a folder (its image files, hidden ones excluded), or a glob pattern
  /// (POSIX glob(3), when it holds * ? or [; it may match in several folders). Throws
  /// FrameSourceError for a missing path, a path that is not a folder, a folder without images,
  /// a pattern that matches no file, a folder that cannot be listed, and paced without a rate.
  explicit ImageFolderSource(const std::string& folder_or_pattern,
                             const SourceOptions& options = {});

  /// The next readable file. An unreadable one (or one of another size than the first frame) is
  /// skipped with a warning, or throws, as options.on_unreadable says. Throws also when the end
  /// is reached without a single readable file.
  std::optional<Frame> next() override;
  std::string describe() const override;
  double nominal_rate_hz() const override { return options_.rate_hz; }

  /// The files, in the order they are delivered.
  const std::vector<std::filesystem::path>& files() const { return files_; }
  /// Files skipped so far as unreadable.
  int skipped_frames() const { return skipped_; }

 private:
  void warn(const std::string& message) const;

  std::string spec_;
  SourceOptions options_;
  std::vector<std::filesystem::path> files_;
  std::size_t next_index_ = 0;
  int delivered_ = 0;
  int skipped_ = 0;
  cv::Size frame_size_;  // of the first frame delivered
  Pacer pacer_;
};

}  // namespace papertrack::camera
