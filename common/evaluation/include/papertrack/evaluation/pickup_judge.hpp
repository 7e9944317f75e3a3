#pragma once
// Whether a pick-up succeeded, judged from the simulator's ground truth (docs/pickup.md): the
// criterion of the pick-up evaluation and of `papertrack demo --task pickup`. The controller
// never sees any of this; only the judge and the evaluation's oracle do.
//
// Success: for hold_s without a break, the true sheet's lowest point is at least
// min_lowest_m above the table, the left hand holds it and no right fingertip touches it (held
// by the left hand alone), and the tracked model (when one is judged) is within
// max_model_rms_mm RMS of the true sheet.

#include <optional>
#include <string>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"
#include "papertrack/robot/hand_geometry.hpp"
#include "papertrack/robot/robot_types.hpp"
#include "papertrack/sim/world_state.hpp"

namespace papertrack::evaluation {

struct PickupCriterion {
  double min_lowest_m = 0.10;
  double hold_s = 2.0;
  double max_model_rms_mm = 5.0;
  /// A right fingertip whose centre is within its radius plus this of a sheet node touches it.
  double touch_tolerance_m = 0.003;
};

/// One instant as the judge sees it.
struct PickupSample {
  double time_s = 0.0;
  const sim::SheetMesh* truth = nullptr;      // required
  const robot::RobotState* robot = nullptr;   // required: the robot's own state
  const models::PaperState* model = nullptr;  // the tracked model; null: not judged (oracle)
};

/// What the judge concluded so far.
struct PickupVerdict {
  bool success = false;
  double success_time_s = 0.0;      // when the hold_s had passed (the sample's clock)
  double best_hold_s = 0.0;         // longest unbroken hold so far
  double highest_lowest_m = 0.0;    // highest lowest point seen while the left hand held
  double worst_model_rms_mm = 0.0;  // over the samples that counted towards the best hold
  /// Why the current sample does not count ("" when it does): the first unmet condition.
  std::string not_held_because;
};

class PickupJudge {
 public:
  explicit PickupJudge(PickupCriterion criterion = {},
                       robot::HandGeometry right_hand = robot::HandGeometry::three_finger());

  /// Takes one sample (time ascending). Once successful, the verdict stays so. Throws
  /// std::invalid_argument when truth or robot is missing.
  const PickupVerdict& add(const PickupSample& sample, const markers::SheetLayout& layout);
  const PickupVerdict& verdict() const { return verdict_; }

  /// A one-line account of a run that did not succeed, from the best hold seen.
  std::string failure_summary() const;

 private:
  PickupCriterion criterion_;
  robot::HandGeometry right_hand_;
  PickupVerdict verdict_;
  std::optional<double> hold_start_s_;
  double hold_worst_rms_mm_ = 0.0;
};

/// The lowest z of the true sheet, metres.
double lowest_point_m(const sim::SheetMesh& truth);

}  // namespace papertrack::evaluation
