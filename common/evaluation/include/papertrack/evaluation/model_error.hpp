#pragma once
// How far a paper model's state is from the simulator's ground truth (docs/accuracy.md,
// "Accuracy, measured"): the figures of docs/accuracy.md and of the end-to-end integration test.
// Every figure compares the same paper point in both: a model node with the true sheet at the
// node's paper position, a marker's centre with the true surface point at the marker's centre.

#include <vector>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::evaluation {

struct ModelError {
  /// Model nodes against the true surface at the same paper points, mm.
  double surface_rms_mm = 0.0;
  double surface_max_mm = 0.0;
  /// Marker centres (translation of world_T_marker) against the true surface, mm: all markers,
  /// and split by whether the update saw them.
  double center_rms_mm = 0.0;
  double center_max_mm = 0.0;
  double seen_center_rms_mm = 0.0;
  double hidden_center_rms_mm = 0.0;
  int seen_markers = 0;
  int hidden_markers = 0;
  /// Angle between each marker's z axis and the true paper normal at its centre, degrees (RMS).
  double marker_normal_rms_deg = 0.0;
  /// Grid edges (along rows and columns) against their paper lengths, percent of the length.
  double edge_rms_percent = 0.0;
  double edge_max_percent = 0.0;
};

/// The errors of `state` against the true sheet. Throws std::invalid_argument when the state
/// has no surface or the truth's paper size differs from the layout's.
ModelError model_error(const models::PaperState& state, const sim::SheetMesh& truth,
                       const markers::SheetLayout& layout);

/// Per node of the state's surface grid, its distance from the true surface, mm (row-major like
/// the grid): for error maps.
std::vector<double> node_errors_mm(const models::PaperState& state, const sim::SheetMesh& truth);

/// Running RMS and max over many frames.
struct ErrorAccumulator {
  void add(const ModelError& e);
  /// RMS over frames of the per-frame RMS figures, max of the maxima.
  ModelError summary() const;
  int frames = 0;

 private:
  ModelError sum_sq_;  // sums of squares of the RMS fields, maxima of the max fields
};

}  // namespace papertrack::evaluation
