#pragma once
// The detector's view of an OpenCV image: the one place a cv::Mat becomes a GreyImageView.

#include <cstddef>
#include <opencv2/core/mat.hpp>

#include "papertrack/vision/image.hpp"

namespace papertrack::vision {

/// A view of `grey` (CV_8UC1, any row stride). It does not own the pixels: `grey` must outlive it.
inline GreyImageView view_of(const cv::Mat& grey) {
  return {grey.data, grey.cols, grey.rows, static_cast<std::ptrdiff_t>(grey.step)};
}

}  // namespace papertrack::vision
