#pragma once
// How far to trust each node of a model's surface (issue 14): whether data supports it (a marker
// seen in this update lies nearby on the paper), it lies between seen markers (interpolated), or
// beyond all of them (extrapolated), and an uncertainty in mm. The uncertainty is a bound the true
// error stays within for about 90 % of the nodes of each kind on the random scenes
// (bench/random_model_accuracy, docs/accuracy.md): a floor plus the deviation of a bend of radius
// R over the paper distance d to the nearest seen marker, d^2 / (2 R), scaled per kind.
// Computed from the state alone (seen markers and the paper layout), so that any model's state,
// and later Paper3D, can carry it: a plain value per node.

#include <cstdint>
#include <string_view>
#include <vector>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"

namespace papertrack::models {

enum class NodeSupport : std::uint8_t { kData, kInterpolated, kExtrapolated };
std::string_view to_string(NodeSupport support);

struct NodeConfidence {
  NodeSupport support = NodeSupport::kExtrapolated;
  double uncertainty_mm = 0.0;
  double data_distance_mm = 0.0;  // on the paper, to the nearest seen marker's centre
};

struct NodeConfidenceOptions {
  /// A node within this paper distance of a seen marker's centre, and no nearer to an unseen
  /// marker's, is supported by data (about half the standard sheet's marker pitch: the marker's
  /// own cell).
  double data_radius_mm = 25.0;
  /// uncertainty = floor + scale * d^2 / (2 bend_radius), per kind (calibrated, docs/accuracy.md).
  double bend_radius_mm = 80.0;
  /// Fitted on random scenes 1000-1029 so that >= 92 % of each kind's nodes are within, for the
  /// worst of the three models; checked on scenes 1-200 (docs/accuracy.md).
  double data_floor_mm = 1.0;
  double data_scale = 0.25;
  double interpolated_floor_mm = 1.5;
  double interpolated_scale = 0.15;
  double extrapolated_floor_mm = 2.0;
  double extrapolated_scale = 0.8;
};

/// Per node of state.surface (row-major like the grid). No seen marker: every node extrapolated
/// with an infinite uncertainty.
std::vector<NodeConfidence> node_confidence(const PaperState& state,
                                            const markers::SheetLayout& layout,
                                            const NodeConfidenceOptions& options = {});

}  // namespace papertrack::models
