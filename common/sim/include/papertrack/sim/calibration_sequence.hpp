#pragma once
// The synthetic world of a rig calibration (docs/calibration.md): the sheet glued flat on a board
// and moved through random poses in front of a rig, and random rigs with other lenses, so that
// the calibration's tests and benchmarks have ground truth. Same arguments, same poses and rigs,
// on every platform (the simulator's integer hash, no std:: distributions).

#include <cstdint>
#include <vector>

#include "papertrack/geometry/camera.hpp"
#include "papertrack/geometry/camera_rig.hpp"
#include "papertrack/sim/sheet_shapes.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::sim {

struct CalibrationPosesOptions {
  int poses = 25;  // board poses, after the table frame
  /// Frame 0 shows the sheet flat on the table, centred at the origin, long edge along world x
  /// and front face up: the calibration's table frame (calibration::table_T_sheet_flat).
  bool table_frame = true;
  double min_height_m = 0.05;  // of the sheet's centre above the table
  double max_height_m = 0.40;
  double min_tilt_deg = 15.0;  // of the sheet against the line of sight of the camera it faces
  double max_tilt_deg = 45.0;
  /// Where the centre's pixel is drawn, as a share of the image's width and height.
  double min_pixel = 0.1;
  double max_pixel = 0.9;
  /// Corners of the sheet the camera it faces must see (4: the whole sheet). With fewer, part of
  /// the sheet lies outside the image and its dots reach the image's edges and corners, where the
  /// distortion is strongest.
  int min_corners_seen = 4;
};

/// The board poses: pose k faces camera k mod N, its centre on that camera's line of sight
/// through a random pixel, tilted away from the line of sight by a random angle about a random
/// axis, with a random turn about its normal; kept only when that camera sees the centre and
/// min_corners_seen corners of the sheet and the sheet stays above the table. Throws
/// std::invalid_argument for an empty rig or bad options, and std::runtime_error when no such pose
/// is found for a camera.
std::vector<SheetPlacement> calibration_placements(
    const std::vector<geometry::PinholeCamera>& cameras, double width_mm, double height_mm,
    std::uint32_t seed, const CalibrationPosesOptions& options = {});

/// The world of one flat placement (no hands).
WorldState flat_sheet_world(const SheetPlacement& placement, double width_mm, double height_mm,
                            double time_s = 0.0);

/// The world_T_sheet of a placement: the sheet frame is paper (markers.md) in metres, x right
/// along the short edge, y down, z out of the back face.
geometry::Pose3 world_T_sheet(const SheetPlacement& placement);

/// A random rig of `cameras` cameras 0.65-1.0 m above the table around the workspace, tilted
/// 0-35 degrees towards random points of its middle, with random lenses: 1280 x 960, 1024 x 768 or
/// 1600 x 1200 images, fx 0.8-1.3 times the width, fy within 0.3 % of it, principal points within
/// 20 px of the centre, k1 -0.30..-0.12, k2 0.05..0.15, k3 -0.03..0.01, p1, p2 within +-1e-3.
/// Ids cam0..camN-1, frame rate 15 Hz.
geometry::CameraRig random_rig(std::uint32_t seed, int cameras = 5);

}  // namespace papertrack::sim
