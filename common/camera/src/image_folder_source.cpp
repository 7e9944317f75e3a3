#include "papertrack/camera/image_folder_source.hpp"

#include <glob.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <system_error>

#include "papertrack/text/natural_order.hpp"
#include "papertrack/vision/image_io.hpp"

namespace papertrack::camera {

namespace fs = std::filesystem;

const std::vector<std::string>& image_file_extensions() {
  // What cv::imdecode reads in Debian's OpenCV.
  static const std::vector<std::string> extensions = {
      ".png", ".jpg", ".jpeg", ".pgm", ".ppm", ".pnm", ".pbm", ".bmp", ".tif", ".tiff", ".webp"};
  return extensions;
}

namespace {

bool is_glob_pattern(const std::string& s) {
  return s.find_first_of("*?[") != std::string::npos;
}

bool has_image_extension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const auto& known = image_file_extensions();
  return std::find(known.begin(), known.end(), ext) != known.end();
}

bool natural_path_less(const fs::path& a, const fs::path& b) {
  return text::natural_less(a.string(), b.string());
}

// The last named component of a path ("a/b/" and "a/b/." give "b").
std::string last_name(const fs::path& p) {
  std::error_code ec;
  fs::path absolute = fs::absolute(p, ec);
  if (ec) absolute = p;
  absolute = absolute.lexically_normal();
  if (absolute.filename().empty()) absolute = absolute.parent_path();
  return absolute.filename().string();
}

// RAII over glob(3)'s result.
class GlobResult {
 public:
  explicit GlobResult(const std::string& pattern)
      : status_(::glob(pattern.c_str(), GLOB_NOSORT, nullptr, &result_)) {}
  ~GlobResult() { ::globfree(&result_); }
  GlobResult(const GlobResult&) = delete;
  GlobResult& operator=(const GlobResult&) = delete;

  int status() const { return status_; }
  std::vector<fs::path> paths() const {
    std::vector<fs::path> out;
    if (status_ != 0) return out;
    for (std::size_t i = 0; i < result_.gl_pathc; ++i)
      out.emplace_back(result_.gl_pathv[i]);
    return out;
  }

 private:
  glob_t result_{};
  int status_;
};

std::vector<fs::path> list_pattern(const std::string& spec, const std::string& pattern) {
  const GlobResult matches(pattern);
  if (matches.status() == GLOB_NOSPACE) throw FrameSourceError(spec + ": out of memory in glob");
  if (matches.status() == GLOB_ABORTED) throw FrameSourceError(spec + ": cannot read a folder");
  std::vector<fs::path> files;
  for (const fs::path& p : matches.paths()) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) files.push_back(p);
  }
  if (files.empty()) throw FrameSourceError(spec + ": no file matches the pattern");
  return files;
}

std::vector<fs::path> list_folder(const std::string& spec, const fs::path& folder) {
  std::error_code ec;
  const fs::file_status status = fs::status(folder, ec);
  if (!fs::exists(status)) throw FrameSourceError(spec + ": no such folder");
  if (!fs::is_directory(status)) {
    throw FrameSourceError(spec +
                           ": not a folder (a video is video:FILE; a pattern holds * ? or [)");
  }
  std::vector<fs::path> files;
  try {
    for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
      const std::string name = entry.path().filename().string();
      if (name.empty() || name.front() == '.') continue;
      std::error_code file_ec;
      if (entry.is_regular_file(file_ec) && has_image_extension(entry.path())) {
        files.push_back(entry.path());
      }
    }
  } catch (const fs::filesystem_error& e) {
    throw FrameSourceError(spec + ": cannot list the folder: " + e.code().message());
  }
  if (files.empty()) {
    std::string known;
    for (const std::string& ext : image_file_extensions())
      known += (known.empty() ? "" : " ") + ext;
    throw FrameSourceError(spec + ": no image files in the folder (" + known + ")");
  }
  return files;
}

}  // namespace

ImageFolderSource::ImageFolderSource(const std::string& folder_or_pattern,
                                     const SourceOptions& options)
    : spec_("dir:" + folder_or_pattern), options_(options), pacer_(options.rate_hz) {
  if (!(options_.rate_hz >= 0) || !std::isfinite(options_.rate_hz)) {
    throw FrameSourceError(spec_ + ": the rate must be finite and >= 0");
  }
  if (options_.paced && options_.rate_hz <= 0) {
    throw FrameSourceError(spec_ + ": pacing needs a frame rate (a folder does not state one)");
  }
  const bool pattern = is_glob_pattern(folder_or_pattern);
  files_ = pattern ? list_pattern(spec_, folder_or_pattern)
                   : list_folder(spec_, fs::path(folder_or_pattern));
  std::sort(files_.begin(), files_.end(), natural_path_less);
  if (options_.camera_id.empty()) {
    options_.camera_id =
        pattern ? last_name(files_.front().parent_path()) : last_name(fs::path(folder_or_pattern));
  }
}

void ImageFolderSource::warn(const std::string& message) const {
  if (options_.warn) {
    options_.warn(message);
  } else {
    std::cerr << message << '\n';
  }
}

std::optional<Frame> ImageFolderSource::next() {
  while (next_index_ < files_.size()) {
    const std::size_t index = next_index_++;
    const fs::path& file = files_[index];
    vision::GreyImageResult image = vision::read_grey_image(file.string());
    std::string problem = image.error;
    if (image.ok() && delivered_ > 0 && image.image.size() != frame_size_) {
      problem = "size " + std::to_string(image.image.cols) + "x" +
                std::to_string(image.image.rows) + " differs from the first frame's " +
                std::to_string(frame_size_.width) + "x" + std::to_string(frame_size_.height);
    }
    if (!problem.empty()) {
      const std::string what =
          file.filename().string() + " (frame " + std::to_string(index) + "): " + problem;
      if (options_.on_unreadable == OnUnreadableFrame::kStop) {
        throw FrameSourceError(spec_ + ": " + what);
      }
      ++skipped_;
      warn(spec_ + ": skipped " + what + " [" + std::to_string(skipped_) + " skipped]");
      continue;
    }
    if (delivered_ == 0) frame_size_ = image.image.size();
    ++delivered_;
    const auto frame_number = static_cast<std::int64_t>(index);
    if (options_.paced) pacer_.wait_until_due(frame_number);
    Frame frame;
    frame.grey = std::move(image.image);
    frame.frame_number = frame_number;
    frame.capture_time_s = steady_clock_s();
    frame.stream_time_s =
        options_.rate_hz > 0 ? static_cast<double>(frame_number) / options_.rate_hz : 0.0;
    frame.camera_id = options_.camera_id;
    return frame;
  }
  if (delivered_ == 0) {
    throw FrameSourceError(spec_ + ": none of the " + std::to_string(files_.size()) +
                           " files could be read as an image");
  }
  return std::nullopt;
}

std::string ImageFolderSource::describe() const {
  std::string text = spec_ + " (" + std::to_string(files_.size()) + " image" +
                     (files_.size() == 1 ? "" : "s") + ", camera " + options_.camera_id;
  if (options_.rate_hz > 0) {
    char rate[32];
    std::snprintf(rate, sizeof rate, ", %g Hz", options_.rate_hz);
    text += rate;
    text += options_.paced ? ", paced" : ", unpaced";
  }
  return text + ")";
}

}  // namespace papertrack::camera
