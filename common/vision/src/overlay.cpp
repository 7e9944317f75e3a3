#include "papertrack/vision/overlay.hpp"

#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace papertrack::vision {
namespace {

cv::Point2d cv_point(Point2 p) {
  return {p.x, p.y};
}

// Sub-pixel drawing: OpenCV takes fixed-point coordinates with `shift` fractional bits.
constexpr int kShift = 4;
cv::Point fixed(Point2 p) {
  return {cvRound(p.x * (1 << kShift)), cvRound(p.y * (1 << kShift))};
}

}  // namespace

cv::Mat draw_detections(const cv::Mat& grey, std::span<const DetectedMarker> markers) {
  cv::Mat out;
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  for (const DetectedMarker& m : markers) {
    const cv::Scalar colour =
        m.face == Face::kFront ? cv::Scalar(40, 200, 40) : cv::Scalar(0, 140, 255);
    const double bar_spacing =
        std::hypot(m.bars_px[3].x - m.bars_px[0].x, m.bars_px[3].y - m.bars_px[0].y) / 3;
    const int radius = std::max(2, static_cast<int>(bar_spacing * 0.15));
    cv::line(out, fixed(m.bars_px[0]), fixed(m.bars_px[3]), colour, 1, cv::LINE_AA, kShift);
    cv::circle(out, fixed(m.bars_px[0]), radius * (1 << kShift), cv::Scalar(255, 80, 0), 1,
               cv::LINE_AA, kShift);  // B0: the marker's top
    cv::drawMarker(out, cv_point(m.center_px), colour, cv::MARKER_CROSS, radius * 2, 1,
                   cv::LINE_AA);
    for (const DetectedDot& d : m.dots()) {
      cv::circle(out, fixed(d.center_px), radius * (1 << kShift), colour, 1, cv::LINE_AA, kShift);
      const double font = std::clamp(bar_spacing / 60.0, 0.25, 0.6);
      cv::putText(out, std::to_string(d.bar) + std::to_string(d.index),
                  cv_point(d.center_px) + cv::Point2d(radius, -radius), cv::FONT_HERSHEY_PLAIN,
                  font, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
    }
    const std::string label = std::to_string(m.id) + (m.face == Face::kFront ? " F" : " B");
    const double font = std::clamp(bar_spacing / 50.0, 0.35, 1.2);
    cv::putText(out, label, cv_point(m.center_px) + cv::Point2d(radius * 2, radius * 2),
                cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(out, label, cv_point(m.center_px) + cv::Point2d(radius * 2, radius * 2),
                cv::FONT_HERSHEY_SIMPLEX, font, colour, 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace papertrack::vision

namespace papertrack::vision {

cv::Mat tile_mosaic(std::span<const cv::Mat> tiles, const MosaicOptions& options) {
  if (tiles.empty()) throw std::invalid_argument("tile_mosaic: no tiles");
  if (options.columns < 1) throw std::invalid_argument("tile_mosaic: columns must be >= 1");
  if (!(options.scale > 0 && options.scale <= 1))
    throw std::invalid_argument("tile_mosaic: scale must be in (0, 1]");
  if (options.gap_px < 0 || options.background < 0 || options.background > 255)
    throw std::invalid_argument("tile_mosaic: gap_px >= 0 and background in 0..255");
  bool colour = false;
  cv::Size cell;
  std::vector<cv::Mat> scaled;
  for (const cv::Mat& tile : tiles) {
    if (tile.empty() || (tile.type() != CV_8UC1 && tile.type() != CV_8UC3))
      throw std::invalid_argument("tile_mosaic: tiles must be non-empty CV_8UC1 or CV_8UC3");
    colour = colour || tile.type() == CV_8UC3;
    cv::Mat small;
    cv::resize(tile, small, cv::Size(), options.scale, options.scale, cv::INTER_AREA);
    cell.width = std::max(cell.width, small.cols);
    cell.height = std::max(cell.height, small.rows);
    scaled.push_back(std::move(small));
  }
  const int columns = std::min(options.columns, static_cast<int>(tiles.size()));
  const int rows = (static_cast<int>(tiles.size()) + columns - 1) / columns;
  const int gap = options.gap_px;
  cv::Mat out(gap + rows * (cell.height + gap), gap + columns * (cell.width + gap),
              colour ? CV_8UC3 : CV_8UC1, cv::Scalar::all(options.background));
  for (std::size_t k = 0; k < scaled.size(); ++k) {
    const int col = static_cast<int>(k) % columns, row = static_cast<int>(k) / columns;
    const cv::Point at(gap + col * (cell.width + gap), gap + row * (cell.height + gap));
    cv::Mat tile = scaled[k];
    if (colour && tile.type() == CV_8UC1) cv::cvtColor(tile, tile, cv::COLOR_GRAY2BGR);
    tile.copyTo(out(cv::Rect(at, tile.size())));
    if (k < options.labels.size() && !options.labels[k].empty()) {
      const cv::Point text = at + cv::Point(4, 14);
      cv::putText(out, options.labels[k], text, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar::all(0),
                  3, cv::LINE_AA);
      cv::putText(out, options.labels[k], text, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  cv::Scalar::all(255), 1, cv::LINE_AA);
    }
  }
  return out;
}

cv::Mat detection_mosaic(std::span<const cv::Mat> views,
                         std::span<const std::span<const DetectedMarker>> detections,
                         const MosaicOptions& options) {
  if (views.size() != detections.size())
    throw std::invalid_argument("detection_mosaic: one list of detections per view");
  std::vector<cv::Mat> drawn;
  for (std::size_t k = 0; k < views.size(); ++k) {
    if (views[k].empty() || views[k].type() != CV_8UC1)
      throw std::invalid_argument("detection_mosaic: views must be non-empty CV_8UC1");
    drawn.push_back(draw_detections(views[k], detections[k]));
  }
  return tile_mosaic(drawn, options);
}

}  // namespace papertrack::vision
