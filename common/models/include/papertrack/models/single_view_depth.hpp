#pragma once
// Depth of the markers only one camera sees (issue 14, item 3). A single-view pose is well
// determined across its camera's optical axis and poorly along it: its depth comes from the
// marker's imaged size, sigma_Z ~ Z^2 sigma_px / (f L sqrt(N)) for N dots spread L on the paper,
// 5-10 mm at 1 m, and a bent marker adds a bias (19-28 mm seen on curled sheets). Paper does not
// stretch: the chord from the marker's centre to a neighbour's is its paper distance d, less
// d^3 / (24 R^2) on a bend of radius R (under 0.6 mm for neighbours 45 mm apart on an 8 cm
// curl). So the centre lies on its camera's ray where that ray is d from each well-determined
// (multi-view) neighbour; each neighbour gives a depth, as sure as the chord is over the cosine
// between the chord and the ray. The pose is moved along the ray to the depth that fuses these
// with its own, each weighted by its variance (a robust, Huber-weighted mean).
//
// The three models call it on their input's poses before using them (the isometric model also
// fits the dots' rays, which need no depth).

#include <span>
#include <vector>

#include "papertrack/estimation/marker_pose.hpp"
#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"

namespace papertrack::models {

struct SingleViewDepthOptions {
  bool enabled = true;
  double pixel_sigma_px = 0.5;  // of a dot, for the pose's own depth sigma
  /// Uncertainty of a chord as a paper distance: its shortening on a bend (d^3 / 24 R^2) and the
  /// neighbour's own error. (Growing it with d, to favour the nearest neighbours, was worse.)
  double chord_sigma_m = 0.7e-3;
  /// Neighbours whose centres are at most this far on the paper (about 1.5 marker pitches).
  double max_neighbour_mm = 75.0;
  /// A neighbour's depth is used while the chord's cosine with the ray's normal plane gives a
  /// sigma below this (a chord across the ray says little about depth).
  double max_neighbour_sigma_m = 10e-3;
};

/// The single-view poses' depths fused as above; multi-view poses unchanged. Writes `poses`
/// (a copy of input.poses) and returns `input` with its poses pointing there.
ModelInput with_single_view_depths(const ModelInput& input, const markers::SheetLayout& layout,
                                   std::vector<estimation::MarkerPose>& poses,
                                   const SingleViewDepthOptions& options = {});

}  // namespace papertrack::models
