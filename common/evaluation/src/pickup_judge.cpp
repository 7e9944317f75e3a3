#include "papertrack/evaluation/pickup_judge.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "papertrack/evaluation/model_error.hpp"

namespace papertrack::evaluation {
namespace {

const robot::HandState* hand(const robot::RobotState& state, robot::HandSide side) {
  for (const robot::HandState& h : state.hands)
    if (h.hand == side) return &h;
  return nullptr;
}

bool touches_sheet(const robot::HandState& hand, const sim::SheetMesh& truth, double reach_m) {
  for (const robot::FingertipState& tip : hand.fingertips)
    for (const Eigen::Vector3d& node : truth.nodes_m)
      if ((node - tip.position_m).squaredNorm() < reach_m * reach_m) return true;
  return false;
}

}  // namespace

double lowest_point_m(const sim::SheetMesh& truth) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& node : truth.nodes_m)
    lowest = std::min(lowest, node.z());
  return lowest;
}

PickupJudge::PickupJudge(PickupCriterion criterion, robot::HandGeometry right_hand)
    : criterion_(criterion), right_hand_(std::move(right_hand)) {}

const PickupVerdict& PickupJudge::add(const PickupSample& sample,
                                      const markers::SheetLayout& layout) {
  if (!sample.truth || !sample.robot)
    throw std::invalid_argument("PickupJudge: a sample needs the true sheet and the robot state");
  if (verdict_.success) return verdict_;
  const robot::HandState* left = hand(*sample.robot, robot::HandSide::kLeft);
  const robot::HandState* right = hand(*sample.robot, robot::HandSide::kRight);
  const double lowest = lowest_point_m(*sample.truth);
  double rms_mm = 0.0;
  std::string why;
  char line[160];
  if (!left || !left->holding) {
    why = "the left hand does not hold the sheet";
  } else {
    verdict_.highest_lowest_m = std::max(verdict_.highest_lowest_m, lowest);
    if (right && (right->holding ||
                  touches_sheet(*right, *sample.truth,
                                right_hand_.fingertip_radius_m + criterion_.touch_tolerance_m))) {
      why = "the right hand still touches the sheet";
    } else if (lowest < criterion_.min_lowest_m) {
      std::snprintf(line, sizeof line, "lowest point %.0f mm above the table (< %.0f mm)",
                    lowest * 1e3, criterion_.min_lowest_m * 1e3);
      why = line;
    } else if (sample.model) {
      if (!sample.model->initialised || sample.model->surface.nodes_m.empty()) {
        why = "no tracked model";
      } else {
        rms_mm = model_error(*sample.model, *sample.truth, layout).surface_rms_mm;
        if (rms_mm > criterion_.max_model_rms_mm) {
          std::snprintf(line, sizeof line, "model %.1f mm RMS from the true sheet (> %.1f mm)",
                        rms_mm, criterion_.max_model_rms_mm);
          why = line;
        }
      }
    }
  }
  verdict_.not_held_because = why;
  if (!why.empty()) {
    hold_start_s_.reset();
    return verdict_;
  }
  if (!hold_start_s_) {
    hold_start_s_ = sample.time_s;
    hold_worst_rms_mm_ = 0.0;
  }
  hold_worst_rms_mm_ = std::max(hold_worst_rms_mm_, rms_mm);
  const double held_s = sample.time_s - *hold_start_s_;
  if (held_s >= verdict_.best_hold_s) {
    verdict_.best_hold_s = held_s;
    verdict_.worst_model_rms_mm = hold_worst_rms_mm_;
  }
  if (held_s >= criterion_.hold_s) {
    verdict_.success = true;
    verdict_.success_time_s = sample.time_s;
  }
  return verdict_;
}

std::string PickupJudge::failure_summary() const {
  if (verdict_.success) return "";
  char line[256];
  if (verdict_.highest_lowest_m <= 0.0 && verdict_.best_hold_s <= 0.0)
    return "the left hand never held the sheet";
  std::snprintf(line, sizeof line,
                "held at most %.1f s of %.1f s (lowest point at best %.0f mm); last: %s",
                verdict_.best_hold_s, criterion_.hold_s, verdict_.highest_lowest_m * 1e3,
                verdict_.not_held_because.empty() ? "held" : verdict_.not_held_because.c_str());
  return line;
}

}  // namespace papertrack::evaluation
