#pragma once
// What the 3D estimation consumes: the dots of one marker as one camera saw them, each with its
// place on the paper and in the image. Plain values, no images and no detector types, so that
// detections from any source (the detector, a DDS message, the simulator's ground truth) feed the
// same code. Detections arrive as MarkerPixels (from_detections.hpp, library
// papertrack::estimation_vision, converts the detector's); make_observation adds the paper
// positions from the sheet layout.

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "papertrack/markers/sheet_layout.hpp"

namespace papertrack::estimation {

/// Dot C_ij of a marker (markers.md): bar i in 0..3, index j in 0..4. The pair names the same
/// paper point on both faces.
inline constexpr int kMaxDotKeys = markers::kBarCount * markers::kMaxDotsPerBar;
inline constexpr int dot_key(int bar, int index) {
  return bar * markers::kMaxDotsPerBar + index;
}
inline constexpr bool is_valid_dot_identity(int bar, int index) {
  return bar >= 0 && bar < markers::kBarCount && index >= 0 && index < markers::kMaxDotsPerBar;
}

/// One dot seen in one image.
struct DotObservation {
  int bar = 0;
  int index = 0;
  Eigen::Vector2d paper_mm = Eigen::Vector2d::Zero();  // paper coordinates (markers.md)
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();  // OpenCV pixel convention, distorted
};

/// The dots of one marker in one camera's image.
///
/// The marker frame the estimates are given in: origin at `center_paper_mm` on the paper, x along
/// paper x, y along paper y, z = paper z (out of the back face), metres. A dot's point in that
/// frame is ((paper_mm - center_paper_mm) / 1000, 0).
struct MarkerObservation {
  std::size_t camera_index = 0;  // into the estimator's cameras
  int marker_id = 0;
  Eigen::Vector2d center_paper_mm = Eigen::Vector2d::Zero();  // centre of the marker's rectangle
  std::vector<DotObservation> dots;
};

/// A dot's identity and pixel, before its paper position is looked up.
struct DotPixel {
  int bar = 0;
  int index = 0;
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();
};

/// The dots of one marker in one camera's image as a detector reports them: identities and
/// pixels only. What the tracker takes in (tracking::PaperTracker::store); the paper positions are
/// looked up once, by make_observation.
struct MarkerPixels {
  std::size_t camera_index = 0;
  int marker_id = 0;
  std::vector<DotPixel> dots;
};

/// The observation of `marker` with paper positions from `layout`. Nothing when the layout has no
/// marker of its id. Dots the marker does not have (a bar or index out of its code) and dots with
/// a non-finite pixel are left out.
std::optional<MarkerObservation> make_observation(const markers::SheetLayout& layout,
                                                  const MarkerPixels& marker);

/// make_observation of each marker; markers of ids the layout does not have are left out.
std::vector<MarkerObservation> make_observations(const markers::SheetLayout& layout,
                                                 std::span<const MarkerPixels> markers);

/// The point of a paper position in the marker frame of an observation, metres (z = 0).
inline Eigen::Vector3d marker_point_m(const Eigen::Vector2d& paper_mm,
                                      const Eigen::Vector2d& center_paper_mm) {
  const Eigen::Vector2d d = (paper_mm - center_paper_mm) * 1e-3;
  return {d.x(), d.y(), 0.0};
}

}  // namespace papertrack::estimation
