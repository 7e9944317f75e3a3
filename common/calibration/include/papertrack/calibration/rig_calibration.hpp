#pragma once
// Calibrating a whole camera rig from the marker sheet itself (docs/calibration.md): intrinsics
// and poses of every camera in one world frame, from views of the sheet (held flat, on a board or
// lying on the table) in many poses, each seen by one or more cameras at once.
//
// The method: per camera an initial intrinsic guess from its views (cv::calibrateCamera on the
// dots, Zhang's homography method inside), initial camera poses from views seen by several
// cameras at once (a maximum spanning tree over the camera-view graph from the first camera,
// each edge the shared view with the most dots), then one joint bundle adjustment in Ceres over
// all intrinsics (fx, fy, cx, cy, k1, k2, p1, p2, k3), all camera poses and all sheet poses, with
// a Huber loss on the dots' sub-pixel centres; dots that still miss by more than `outlier_px`
// are dropped and the adjustment is run once more. Standard deviations come from ceres::Covariance.
//
// The sheet frame is the paper's (markers.md) in metres: a dot at paper (x, y) mm is the point
// (x / 1000, y / 1000, 0). Offline only: no images (the caller detects), no DDS.

#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "papertrack/estimation/observation.hpp"
#include "papertrack/geometry/camera.hpp"
#include "papertrack/geometry/camera_rig.hpp"

namespace papertrack::calibration {

/// The data cannot support a calibration (no frames, a camera that never sees the sheet, a rig
/// that is not connected, mixed image sizes, degenerate poses) or the solver failed. The message
/// is one line that says why.
class CalibrationFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One camera's image of the sheet in one frame: the markers it detected there.
struct SheetView {
  std::size_t camera_index = 0;  // into CalibrationProblem::camera_ids
  std::size_t frame_index = 0;   // into CalibrationProblem::frame_names
  int width_px = 0;              // the image's size (all of one camera's must agree)
  int height_px = 0;
  std::vector<estimation::MarkerObservation> markers;
};

struct CalibrationProblem {
  double sheet_width_mm = 210.0;  // the paper's size: its centre is the table frame's origin
  double sheet_height_mm = 297.0;
  std::vector<std::string> camera_ids;
  std::vector<std::string> frame_names;  // one sheet pose each
  std::vector<SheetView> views;
};

/// Which of the five distortion terms stay fixed at 0 (as OpenCV's CALIB_FIX_K3 and
/// CALIB_ZERO_TANGENT_DIST do): for lenses whose model has fewer terms, or views too few to fix
/// them. With known intrinsics every term keeps its given value anyway.
struct FixedDistortion {
  bool k1 = false, k2 = false, p1 = false, p2 = false, k3 = false;
};

struct CalibrationOptions {
  /// The frame in which the sheet lies flat on the table: it becomes the world (plane z = 0,
  /// the sheet's centre the origin, its long edge the x axis, its front face up; docs/rig.md).
  /// None: the first camera's frame is the world.
  std::optional<std::size_t> table_frame;
  /// Known intrinsics, one per camera in camera_ids order: only the poses are solved for.
  std::optional<std::vector<geometry::CameraIntrinsics>> known_intrinsics;
  FixedDistortion fixed_distortion;
  double huber_px = 1.0;
  /// After the first adjustment, dots further off than this are outliers and dropped.
  double outlier_px = 2.0;
  /// Each marker's dots are first predicted by the homography of its 8 nearest neighbours' dots
  /// (small enough that the lens hardly bends it): a marker with a wrong id lands a marker pitch
  /// away and is dropped when its median error exceeds this, as is any dot further off.
  double homography_tolerance_px = 15.0;
  int max_iterations = 200;
  bool covariance = true;
  /// Fewest dots for a view to take part.
  int min_view_dots = 20;
  double frame_rate_hz = 0.0;  // written into the rig's files; 0 = not stated
};

/// 1-sigma uncertainties from the adjustment's covariance, scaled by the residuals' variance.
/// Zero for fixed parameters.
struct ParameterDeviations {
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();   // camera centre, world axes
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();  // small rotations about camera axes
};

struct CameraReport {
  std::string camera_id;
  double reprojection_rms_px = 0;
  double reprojection_max_px = 0;
  int views = 0;
  int dots = 0;
  int outlier_dots = 0;
  /// Largest angle between two of its views' sheet normals, degrees.
  double max_tilt_between_views_deg = 0;
  /// Share of a 10 x 10 grid of image cells that hold a dot.
  double coverage = 0;
  ParameterDeviations deviations;
  std::vector<std::string> warnings;
  /// The pixels of the dots used (the coverage picture).
  std::vector<Eigen::Vector2d> dot_pixels_px;
  int width_px = 0, height_px = 0;
};

struct CalibrationResult {
  geometry::CameraRig rig;
  /// "table (frame NAME)" or "camera ID".
  std::string world_frame;
  std::vector<CameraReport> cameras;  // camera_ids order
  /// The sheet's pose in each frame (world_T_sheet); none for frames no view used.
  std::vector<std::optional<geometry::Pose3>> world_T_sheet;
  std::vector<std::string> warnings;  // about the whole data set (e.g. a sheet not flat)
  double reprojection_rms_px = 0;
  int iterations = 0;
};

/// Calibrates the rig. Throws CalibrationFailure with the reason when the data cannot support it.
CalibrationResult calibrate_rig(const CalibrationProblem& problem,
                                const CalibrationOptions& options = {});

/// The world_T_sheet of a sheet lying flat on the table as the world frame defines it: centre at
/// the origin, paper y (the long edge) along world x, paper x along world y, the front face up
/// (paper z, out of the back face, down).
geometry::Pose3 table_T_sheet_flat(double width_mm, double height_mm);

}  // namespace papertrack::calibration
