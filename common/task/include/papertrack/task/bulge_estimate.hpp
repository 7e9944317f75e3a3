#pragma once
// The bulge of a sheet pushed together along its long axis, as the paper estimates it (paper
// section VI): along each long edge, a 4th-order polynomial through the marker centres gives the
// height over the table (world z; the table is z = 0) as a function of the paper coordinate along
// that edge; its maximum is the edge's peak. The line through the two peaks is the ridge: where
// it meets the paper's edges are the grasp points of the pinching hand, and its direction is the
// ridge's (the pinch closes across it).
//
// Plain inputs and outputs, no models, no robot: the task controller fills the samples from a
// PaperState and the sheet layout (marker_samples in pickup_controller.hpp).

#include <Eigen/Core>
#include <array>
#include <span>
#include <string>

namespace papertrack::task {

/// One point on the sheet: where it is on the paper and where the model puts it in the world.
struct SheetSample {
  Eigen::Vector2d paper_mm = Eigen::Vector2d::Zero();  // markers.md paper coordinates
  Eigen::Vector3d world_m = Eigen::Vector3d::Zero();   // world, table plane z = 0
  bool trusted = true;  // seen in this update (or, later, a trusted node/marker of the model)
};

struct BulgeParams {
  int polynomial_order = 4;  // the paper's; lowered to (points - 1) on an edge with fewer points
  /// Samples within this distance (paper x) of the smallest / largest paper x are that long
  /// edge's. Marker centres of one column share their x exactly; 5 mm tolerates rounding.
  double edge_band_mm = 5.0;
  /// Paper x of the two long edges, where the grasp points are put (A4: 0 and 210 mm).
  double paper_edge_low_x_mm = 0.0;
  double paper_edge_high_x_mm = 210.0;
  /// Leave out samples that are not trusted (markers not seen in this update).
  bool trusted_only = false;
  /// > 0: fit each edge only through the samples within this distance (paper y) of its highest
  /// sample, a local fit for dense samples (a 4th-order polynomial over a whole edge of 25
  /// nodes cannot follow a narrow ridge with flat paper either side). 0: the whole edge.
  double fit_half_window_mm = 0.0;
  /// Fewest samples per edge: 3 fit a parabola, the least that has a peak.
  int min_samples_per_edge = 3;
};

/// One long edge's fit.
struct EdgeFit {
  double paper_x_mm = 0.0;       // the edge's samples' mean paper x
  int samples = 0;               // used in the fit
  int order = 0;                 // of the polynomials fitted
  double peak_paper_y_mm = 0.0;  // where the height is largest, within the samples' range
  Eigen::Vector3d peak_world_m = Eigen::Vector3d::Zero();  // the fitted curve's point there
  double peak_height_m = 0.0;                              // its world z
  double base_height_m = 0.0;   // the lowest sample's z (the flat part on the table)
  double residual_rms_m = 0.0;  // RMS distance of the samples from the fitted curve
};

struct BulgeEstimate {
  bool valid = false;
  std::string reason;  // why not valid ("edge x=...: 2 samples, need 3"), empty when valid
  /// [0]: the edge of smaller paper x, [1]: the larger.
  std::array<EdgeFit, 2> edges;
  /// The ridge line through the two peaks, extended to the paper's edges (paper_edge_low_x_mm and
  /// paper_edge_high_x_mm): the grasp point of a hand reaching in from either long edge.
  std::array<Eigen::Vector3d, 2> grasp_points_m{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  /// Unit, world, from the low-x edge's peak to the high-x edge's peak.
  Eigen::Vector3d ridge_direction = Eigen::Vector3d::UnitX();
  /// The lower peak's height over its own edge's base (a ridge is as graspable as its lower end).
  double bulge_height_m = 0.0;
  double residual_rms_m = 0.0;  // both edges' samples together
};

/// The bulge from these samples (any order). Never throws for bad data: too few samples on an
/// edge, non-finite positions or coincident edges give valid = false with a reason. Throws
/// std::invalid_argument for bad params (order < 2, band <= 0, min_samples_per_edge < 3).
BulgeEstimate estimate_bulge(std::span<const SheetSample> samples, const BulgeParams& params = {});

/// Where the sheet stands above a height across the ridge: along `across` (horizontal, unit)
/// through `centre_m`, the outermost offsets (metres, along `across`) of the samples that lie
/// within `band_m` of that vertical plane, within `reach_m` of the centre, and above height_m.
/// The pinching hand opens wider than this so that its fingertips come down beside the ridge, not
/// on it.
struct RidgeSpan {
  bool valid = false;  // some sample of the band stands above the height
  double low_m = 0.0;
  double high_m = 0.0;
  int samples = 0;  // in the band
};
RidgeSpan ridge_span(std::span<const SheetSample> samples, const Eigen::Vector3d& centre_m,
                     const Eigen::Vector3d& across, double height_m, double band_m, double reach_m);

}  // namespace papertrack::task
