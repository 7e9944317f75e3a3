#pragma once
// Pictures of detections for people: ids, faces and numbered dots drawn over the camera image.

#include <opencv2/core/mat.hpp>
#include <span>

#include "papertrack/vision/marker_detector.hpp"

namespace papertrack::vision {

/// A colour copy of `grey` (CV_8UC1) with every marker drawn: its bar axis, the centre, the id
/// and face ("F"/"B") beside it, and each dot circled and labelled with its bar and index ("ij").
/// Front markers are drawn in green, back markers in orange.
cv::Mat draw_detections(const cv::Mat& grey, std::span<const DetectedMarker> markers);

}  // namespace papertrack::vision
