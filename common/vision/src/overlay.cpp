#include "papertrack/vision/overlay.hpp"

#include <opencv2/imgproc.hpp>
#include <string>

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
