#include "papertrack/vision/image_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string_view>

namespace papertrack::vision {

GreyImageResult to_grey8(const cv::Mat& decoded) {
  GreyImageResult out;
  if (decoded.empty()) {
    out.error = "not a readable image (unknown format, truncated or corrupt)";
    return out;
  }
  cv::Mat grey;
  switch (decoded.channels()) {
    case 1:
      grey = decoded;
      break;
    case 3:
      cv::cvtColor(decoded, grey, cv::COLOR_BGR2GRAY);
      break;
    case 4:
      cv::cvtColor(decoded, grey, cv::COLOR_BGRA2GRAY);
      break;
    default:
      out.error = "unsupported image with " + std::to_string(decoded.channels()) + " channels";
      return out;
  }
  switch (grey.depth()) {
    case CV_8U:
      break;
    case CV_16U:
      grey.convertTo(grey, CV_8U, 1.0 / 256.0);
      break;
    default:
      out.error = "unsupported pixel depth (only 8- and 16-bit unsigned images are read)";
      return out;
  }
  if (grey.cols < kMinImageSidePx || grey.rows < kMinImageSidePx) {
    out.error = "image is " + std::to_string(grey.cols) + "x" + std::to_string(grey.rows) +
                ", smaller than the " + std::to_string(kMinImageSidePx) + "x" +
                std::to_string(kMinImageSidePx) + " minimum";
    return out;
  }
  out.image = grey.isContinuous() ? grey : grey.clone();
  return out;
}

namespace {

// The codecs behind cv::imdecode print their own complaints to stderr ("libpng error: ...");
// the caller reports one line of its own instead, so stderr is parked on /dev/null meanwhile.
class SilencedStderr {
 public:
  SilencedStderr() : saved_(::dup(STDERR_FILENO)) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
    if (null >= 0) ::close(null);
  }
  ~SilencedStderr() {
    if (saved_ >= 0) {
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
    }
  }
  SilencedStderr(const SilencedStderr&) = delete;
  SilencedStderr& operator=(const SilencedStderr&) = delete;

 private:
  int saved_;
};

bool starts_with(const std::vector<unsigned char>& b, std::initializer_list<unsigned char> sig) {
  return b.size() >= sig.size() && std::equal(sig.begin(), sig.end(), b.begin());
}

// Truncated PNG and JPEG files still decode partially with a warning; their end markers tell.
bool looks_truncated(const std::vector<unsigned char>& b) {
  auto tail_has = [&](std::string_view marker, std::size_t window) {
    const std::size_t from = b.size() > window ? b.size() - window : 0;
    return std::search(b.begin() + static_cast<std::ptrdiff_t>(from), b.end(), marker.begin(),
                       marker.end()) != b.end();
  };
  if (starts_with(b, {0x89, 'P', 'N', 'G'})) return !tail_has("IEND", 16);
  if (starts_with(b, {0xff, 0xd8})) return !tail_has("\xff\xd9", 64);
  return false;
}

}  // namespace

GreyImageResult decode_grey_image(const std::vector<unsigned char>& bytes) {
  if (bytes.empty()) return {{}, "empty file"};
  if (looks_truncated(bytes)) return {{}, "truncated image file (no end marker)"};
  cv::Mat decoded;
  try {
    const SilencedStderr quiet;
    decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED | cv::IMREAD_ANYDEPTH);
  } catch (const cv::Exception&) {
    return {{}, "not a readable image (decoder failed)"};
  }
  return to_grey8(decoded);
}

GreyImageResult read_grey_image(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return {{}, std::string("cannot open: ") + std::strerror(errno)};
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(file)),
                                   std::istreambuf_iterator<char>());
  if (file.bad()) return {{}, "read error"};
  return decode_grey_image(bytes);
}

}  // namespace papertrack::vision
