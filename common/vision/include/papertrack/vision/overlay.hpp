#pragma once
// Pictures of detections for people: ids, faces and numbered dots drawn over the camera image.

#include <opencv2/core/mat.hpp>
#include <span>
#include <string>

#include "papertrack/vision/marker_detector.hpp"

namespace papertrack::vision {

/// A colour copy of `grey` (CV_8UC1) with every marker drawn: its bar axis, the centre, the id
/// and face ("F"/"B") beside it, and each dot circled and labelled with its bar and index ("ij").
/// Front markers are drawn in green, back markers in orange.
cv::Mat draw_detections(const cv::Mat& grey, std::span<const DetectedMarker> markers);

}  // namespace papertrack::vision

namespace papertrack::vision {

/// How tile_mosaic lays out its tiles.
struct MosaicOptions {
  int columns = 3;       // tiles per row (>= 1); rows follow from the tile count
  double scale = 0.25;   // each tile is resized by this factor (0 < scale <= 1)
  int gap_px = 4;        // between tiles and around them, in the mosaic's pixels
  int background = 255;  // grey level of the gaps
  /// Drawn at each tile's top-left corner when given (one per tile, or fewer).
  std::span<const std::string> labels = {};
};

/// The tiles (CV_8UC1 or CV_8UC3, any sizes: each is scaled by `scale`, cells are as large as
/// the largest) side by side in rows of `columns`, row-major. The mosaic is grey when every tile
/// is grey, colour otherwise. Throws std::invalid_argument for no tiles, an empty tile, another
/// pixel type, or options out of range.
cv::Mat tile_mosaic(std::span<const cv::Mat> tiles, const MosaicOptions& options = {});

/// The views of one moment (e.g. the five cameras of a rig) with each view's detections drawn by
/// draw_detections at full resolution, then composed by tile_mosaic: the picture of a rig at
/// work. `detections[k]` belongs to `views[k]`; sizes must match (std::invalid_argument).
cv::Mat detection_mosaic(std::span<const cv::Mat> views,
                         std::span<const std::span<const DetectedMarker>> detections,
                         const MosaicOptions& options = {});

}  // namespace papertrack::vision
