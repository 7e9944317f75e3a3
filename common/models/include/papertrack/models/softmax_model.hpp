#pragma once
// The paper's mathematical model (section V-A, eq. 1): each seen marker is a plane patch, an affine
// map F_i(p) = A_i (p_x, p_y, 1)^T from paper to world fitted by least squares to the marker's
// dots, and the surface is the soft-max blend of the patches with Gaussian kernels of bandwidth
// sigma centred on the markers:
//   S(p) = sum_i g(p - p_i) F_i(p) / sum_i g(p - p_i),  g(r) = exp(-|r|^2 / (2 sigma^2)).
// One-shot: no memory of the surface, no distance preservation (the paper expects it to fail
// where many markers are hidden). Hidden markers keep the pose they had when last seen.

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"
#include "papertrack/models/single_view_depth.hpp"

namespace papertrack::models {

struct SoftMaxOptions {
  /// Kernel bandwidth on the paper. Small: piecewise planar patches; large: one smooth blend
  /// (paper Fig. 5b). The default is about half the marker pitch of the standard sheet.
  double sigma_mm = 20.0;
  /// Node grid: this many quads per marker pitch (the grid every model shares).
  int quads_per_marker = 4;
  /// Single-view poses moved to the depth their multi-view neighbours give (single_view_depth.hpp).
  SingleViewDepthOptions single_view_depth = {};
};

class SoftMaxModel final : public PaperModel {
 public:
  /// Throws std::invalid_argument when sigma_mm is not a positive finite number or
  /// quads_per_marker < 1.
  SoftMaxModel(const markers::SheetLayout& layout, const SoftMaxOptions& options = {});

  ModelKind kind() const override { return ModelKind::kSoftMax; }
  const PaperState& update(const ModelInput& input) override;
  const PaperState& state() const override { return state_; }
  void reset() override;

  const SoftMaxOptions& options() const { return options_; }

 private:
  /// The affine patch of one marker in a centred form: F(p) = linear (p - c) + offset, with p and c
  /// in mm and the result in metres.
  struct Patch {
    Eigen::Matrix<double, 3, 2> linear = Eigen::Matrix<double, 3, 2>::Zero();
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  };
  static Patch fit_patch(const estimation::MarkerPose& pose, const Eigen::Vector2d& centre_mm);

  markers::SheetLayout layout_;
  SoftMaxOptions options_;
  std::vector<Eigen::Vector2d> centres_mm_;  // per marker, ascending id
  /// Squared paper distance node-to-marker over 2 sigma^2, node-major (node * markers + marker),
  /// and its exponential: the kernel weights depend on the paper only, so they are made once.
  std::vector<double> exponent_;
  std::vector<double> weight_;
  std::vector<bool> ever_seen_;
  // Working memory of update(), kept to avoid allocations.
  std::vector<int> seen_;  // marker indices seen this update
  std::vector<Patch> patches_;
  std::vector<estimation::MarkerPose> fused_poses_;
  PaperState state_;
};

}  // namespace papertrack::models
