#pragma once
// Reading camera images from files into the detector's 8-bit grey format.

#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

namespace papertrack::vision {

/// Smallest image the detector accepts; below this no marker can be complete.
inline constexpr int kMinImageSidePx = 16;

/// Either an 8-bit single-channel image or the reason it could not be had.
struct GreyImageResult {
  cv::Mat image;      // CV_8UC1, empty on error
  std::string error;  // one line, empty on success
  bool ok() const { return error.empty(); }
};

/// Reads an image file. Colour (BGR, BGRA) is converted to grey, 16-bit to 8-bit (top byte);
/// anything else, an unreadable or truncated file, or an image smaller than kMinImageSidePx on a
/// side, gives an error.
GreyImageResult read_grey_image(const std::string& path);

/// The same for bytes already in memory (PNG, JPEG, PGM, TIFF, ...).
GreyImageResult decode_grey_image(const std::vector<unsigned char>& bytes);

/// Converts a decoded image of any common layout to 8-bit grey, or says why it cannot.
GreyImageResult to_grey8(const cv::Mat& decoded);

}  // namespace papertrack::vision
