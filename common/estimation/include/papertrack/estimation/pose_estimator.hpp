#pragma once
// The poses of all markers seen by a rig (docs/estimation.md): for each marker, its dots
// triangulated from all the views that see them and the marker's planar model fitted to
// them by absolute orientation, then refined on the reprojection error in all views at once; a
// single view's homography pose when only one camera sees it. A view that disagrees with the
// fused estimate (RMS reprojection error above a threshold) is dropped and the estimate made
// again without it.
//
// One estimator per thread: estimate() reuses its working memory and is not thread-safe.

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "papertrack/estimation/marker_pose.hpp"
#include "papertrack/estimation/observation.hpp"
#include "papertrack/estimation/planar_pose.hpp"
#include "papertrack/estimation/triangulation.hpp"
#include "papertrack/geometry/camera.hpp"

namespace papertrack::estimation {

struct EstimatorOptions {
  /// Single-view poses: the fallback when one camera sees a marker, and the start of a
  /// multi-view fit that has fewer than three triangulated dots.
  PlanarPoseOptions single_view;
  /// Triangulation of the dots seen by two or more views. One Gauss-Newton step after the
  /// linear solution is as good as three here (docs/estimation.md).
  TriangulationOptions triangulation{.refine_iterations = 1};
  /// Refinement of the absolute-orientation pose on the reprojection error of every dot in every
  /// view (dots seen once count too): it takes about a quarter off the angle error. From that start
  /// one Gauss-Newton step lands within ~1e-4 rad and a few micrometres of the optimum, far inside
  /// the noise (docs/estimation.md), so one is the default; a start from a single view gets
  /// single_view.refine's iterations. RefineMethod::kNone keeps the absolute orientation's pose
  /// (the paper's method).
  RefineOptions multi_view_refine{.max_iterations = 1};
  /// When a view's RMS reprojection error for the fused pose is above this, one view is dropped
  /// and the marker estimated again: with three or more views the one without which the others
  /// agree best, with two the worse-fitting one.
  double max_view_rms_px = 3.0;
};

/// What the last estimate() did with its input.
struct EstimateStats {
  int observations = 0;
  int markers = 0;           // distinct marker ids observed
  int multi_view = 0;        // poses from two or more views
  int single_view = 0;       // poses from one view
  int refused = 0;           // markers with no pose (too few dots, collinear, degenerate)
  int views_dropped = 0;     // views dropped as outliers, over all markers
  int bad_observations = 0;  // camera index out of range, or no finite dot
  int duplicate_views = 0;   // a second observation of a marker by the same camera (ignored)
};

class PoseEstimator {
 public:
  /// Throws std::invalid_argument when there are no cameras or an option is out of range
  /// (min_dots < 4, max_view_rms_px <= 0 or not finite, negative iterations).
  explicit PoseEstimator(std::vector<geometry::PinholeCamera> cameras,
                         EstimatorOptions options = {});
  ~PoseEstimator();
  PoseEstimator(PoseEstimator&&) noexcept;
  PoseEstimator& operator=(PoseEstimator&&) noexcept;

  /// The poses of the markers in `observations` (any order, any number of cameras, each camera
  /// at most once per marker), in ascending id order. Markers without a pose are left out (see
  /// last_stats()). Observations with a camera index out of range or no finite dot are ignored.
  /// The span stays valid until the next call.
  std::span<const MarkerPose> estimate(std::span<const MarkerObservation> observations);

  const EstimateStats& last_stats() const;
  const std::vector<geometry::PinholeCamera>& cameras() const;
  const EstimatorOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace papertrack::estimation
