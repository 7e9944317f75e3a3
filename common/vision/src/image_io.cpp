#include "papertrack/vision/image_io.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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

using Bytes = std::vector<unsigned char>;

std::uint32_t big_endian32(const Bytes& b, std::size_t at) {
  return (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) |
         (std::uint32_t{b[at + 2]} << 8) | std::uint32_t{b[at + 3]};
}

// A PNG is complete when its chain of chunks (length, type, data, CRC) reaches IEND inside the
// file; bytes after IEND are ignored, as decoders do.
bool png_complete(const Bytes& b) {
  std::size_t at = 8;  // after the signature
  while (at + 12 <= b.size()) {
    const std::uint64_t length = big_endian32(b, at);
    const bool iend = std::equal(b.begin() + static_cast<std::ptrdiff_t>(at + 4),
                                 b.begin() + static_cast<std::ptrdiff_t>(at + 8), "IEND");
    const std::uint64_t next = at + 12 + length;
    if (next > b.size()) return false;
    if (iend) return true;
    at = static_cast<std::size_t>(next);
  }
  return false;
}

// A JPEG is complete when its markers reach EOI (FF D9): segments with a length are skipped
// whole (so an EXIF thumbnail's own EOI inside APP1 does not count), entropy-coded data after
// each SOS (several in a progressive file) is scanned to the next marker (FF 00 is a stuffed
// byte, FF D0..D7 are restart markers, FF FF fill). Bytes after EOI are ignored, as decoders do.
bool jpeg_complete(const Bytes& b) {
  std::size_t at = 2;  // after SOI
  while (at + 1 < b.size()) {
    if (b[at] != 0xff) return false;  // not at a marker: corrupt
    const unsigned char marker = b[at + 1];
    if (marker == 0xff) {  // fill byte before a marker
      ++at;
      continue;
    }
    if (marker == 0xd9) return true;                             // EOI
    if (marker == 0x01 || (marker >= 0xd0 && marker <= 0xd7)) {  // no length
      at += 2;
      continue;
    }
    if (at + 4 > b.size()) return false;
    const std::size_t length = (std::size_t{b[at + 2]} << 8) | b[at + 3];
    if (length < 2) return false;
    at += 2 + length;
    if (at > b.size()) return false;
    if (marker != 0xda) continue;
    // SOS: entropy-coded data up to the next marker that is not a stuffed byte or a restart.
    while (at + 1 < b.size()) {
      if (b[at] == 0xff && b[at + 1] != 0x00 && !(b[at + 1] >= 0xd0 && b[at + 1] <= 0xd7)) break;
      ++at;
    }
  }
  return false;
}

// Truncated PNG and JPEG files still decode partially with a warning; their structure tells.
bool looks_truncated(const Bytes& b) {
  if (starts_with(b, {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'})) return !png_complete(b);
  if (starts_with(b, {0xff, 0xd8})) return !jpeg_complete(b);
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
