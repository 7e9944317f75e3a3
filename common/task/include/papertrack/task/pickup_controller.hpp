#pragma once
// The pick-up task controller (docs/task.md): a hierarchical state machine
// (Boost.Statechart, private to pickup_controller.cpp) that picks a sheet off the table with two
// hands as the paper does (section VI): the right hand bulges the sheet, the left hand pinches the
// ridge, the right hand lets go, the left lifts and holds.
//
// No DDS and no clock: the caller delivers Paper3D samples, RobotState samples and timer ticks
// with its own time (now_s, the clock of PaperState::data_time_s and RobotState::time_s), and
// takes the commands and state transitions the controller produced. Every decision uses only
// these PaperState and RobotState samples.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "papertrack/markers/sheet_layout.hpp"
#include "papertrack/models/paper_model.hpp"
#include "papertrack/robot/hand_geometry.hpp"
#include "papertrack/robot/robot_types.hpp"
#include "papertrack/robot/task_state.hpp"
#include "papertrack/task/bulge_estimate.hpp"

namespace papertrack::task {

/// Where the bulge estimate takes its samples from.
enum class BulgeSamples : std::uint8_t {
  kMarkerCentres,  // the paper's: the marker centres of the two outer marker columns
  kEdgeNodes,      // the model's surface nodes on the paper's two long edges (denser)
};

/// Thresholds, motions and timeouts; docs/task.md gives the reason for each default.
struct PickupConfig {
  markers::SheetSpec paper{};  // the sheet's layout (marker paper positions)
  robot::HandGeometry right_hand = robot::HandGeometry::three_finger();
  robot::HandGeometry left_hand = robot::HandGeometry::two_finger();

  // The sheet as tracked.
  double stale_after_s = 0.5;          // Paper3D older than this (now - data_time_s): sheet lost
  double fresh_within_s = 0.2;         // a decision on the sheet needs data at most this old
  double still_window_s = 0.5;         // the sheet must have been still for this long
  double still_translation_m = 0.003;  // centre frame moved at most this within the window
  double still_rotation_rad = 0.035;   // ... and turned at most this (2 degrees)
  double robot_stale_after_s = 0.5;    // RobotState older than this: robot lost (abort)

  // The right hand: approach, lower, bulge.
  double approach_clearance_m = 0.05;  // fingertips this high above the sheet's centre
  double approach_speed_m_s = 0.15;
  double lower_speed_m_s = 0.025;
  double lower_overshoot_m = 0.01;  // target below the surface: contact stops the descent
  double bulge_press_m = 0.003;     // ... there, fingertips this far below the tracked surface
  double bulge_open_m = 0.12;       // thumb to fingers when touching down
  double bulge_closed_m = 0.07;     // after closing: 50 mm of paper pushed into the bulge
  double bulge_close_s = 2.0;       // closing and rising together over this time
  double bulge_rise_m = 0.001;      // the wrist's rise while closing (less than the press)
  double bulge_speed_m_s = 0.05;
  double min_bulge_height_m = 0.015;  // lower: too small to pinch (docs/task.md)
  BulgeSamples bulge_samples = BulgeSamples::kEdgeNodes;  // docs/task.md: why not markers
  bool bulge_trusted_only = false;                        // use only markers seen in that update

  // The left hand: pre-grasp, descend, pinch.
  double pregrasp_clearance_m = 0.05;  // fingertips above the ridge top
  double pinch_open_m = 0.07;          // at least this open before closing
  double pinch_clearance_m = 0.01;     // ... and each fingertip this far beside the ridge
  double pinch_band_m = 0.008;  // model nodes this near the pinch line give the ridge's width
  double pinch_inset_m = 0.04;  // fingertips this far in from the paper's edge
  double pinch_height_fraction = 0.5;  // fingertip centres at this fraction of the ridge height
  double pinch_min_height_m = 0.011;   // ... but at least this high (radius + 3 mm)
  double pinch_speed_m_s = 0.05;

  // Hand-over, lift, hold.
  double handover_stiffness = 0.2;
  double handover_rise_m = 0.05;
  double handover_speed_m_s = 0.03;
  double lift_height_m = 0.42;  // the pinch this high: the sheet's lowest point > 0.1 m
  double lift_speed_m_s = 0.08;
  // Where the lift carries the pinch (x, y), and the world yaw the held sheet's hanging faces are
  // turned to face: the default rig's cam3 and cam4 look along +-y (docs/task.md).
  bool present_sheet = true;
  double present_x_m = 0.0;
  double present_y_m = 0.0;
  double present_face_yaw_rad = 1.5707963267948966;
  double follow_fraction = 0.5;    // the sheet's top rises at least this share of the hand's
  double follow_slack_m = 0.02;    // ... less this slack
  double hold_tolerance_m = 0.05;  // the sheet's top within this below the pinch
  double hold_s = 2.0;

  // Retreat (recover or abort): both hands up and open.
  double retreat_rise_m = 0.10;
  double retreat_min_height_m = 0.20;  // wrist at least this high
  double retreat_speed_m_s = 0.10;

  double reach_tolerance_m = 0.005;  // a wrist within this of its target has reached it
  double opening_tolerance_m = 0.004;

  // Timeouts per state (s).
  double wait_sheet_timeout_s = 20.0;
  double approach_timeout_s = 8.0;
  double lower_timeout_s = 5.0;
  double close_timeout_s = 4.0;    // bulge_close_s + 2 s to settle
  double measure_timeout_s = 0.4;  // below stale_after_s: a hidden bulge is reported as such
  double pregrasp_timeout_s = 8.0;
  double descend_timeout_s = 4.0;
  double pinch_timeout_s = 2.0;
  double handover_timeout_s = 4.0;
  double lift_timeout_s = 12.0;  // up 0.3 m and across the workspace at lift_speed_m_s
  double retreat_timeout_s = 6.0;

  int max_retries = 3;
  double command_period_s = 0.1;  // re-send the current command this often (deadline 0.3 s)

  /// Throws std::invalid_argument with the first bad field.
  void validate() const;
};

/// One change of the active state: the TaskState (the topic's value) just after it, whose
/// last_event caused it ("start", "paper", "robot", "tick") and whose reason is the guard's
/// words, with the state it left.
struct TaskTransition {
  robot::TaskState state;  // time_in_state_s is 0: the leaf was just entered
  std::string from_path;   // robot::path_string of the state left; "" before the start
  double time_in_previous_s = 0.0;
};

/// The pick-up controller. Not thread-safe: one caller delivers all events in time order.
class PickupController {
 public:
  /// Throws std::invalid_argument for a bad config.
  explicit PickupController(PickupConfig config = {});
  ~PickupController();
  PickupController(const PickupController&) = delete;
  PickupController& operator=(const PickupController&) = delete;

  /// A Paper3D sample arrived at now_s.
  void on_paper(const models::PaperState& paper, double now_s);
  /// A RobotState sample arrived at now_s.
  void on_robot(const robot::RobotState& state, double now_s);
  /// The caller's timer: timeouts, coordinated motions and re-sending the current command.
  void on_tick(double now_s);

  /// The newest command not yet taken (both hands' current targets), or nothing.
  std::optional<robot::RobotCommand> take_command();
  /// Transitions since the last call, oldest first.
  std::vector<TaskTransition> take_transitions();
  /// The current state as the TaskState topic carries it; time_s and time_in_state_s are those
  /// of the newest event delivered.
  const robot::TaskState& state() const;
  /// The newest bulge estimate (Measure), or nothing before the first.
  const std::optional<BulgeEstimate>& bulge() const;
  const PickupConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The bulge samples of a PaperState: marker centres (world from world_T_marker, paper from the
/// layout, trusted = seen) or the surface nodes on the paper's long edges (trusted).
std::vector<SheetSample> bulge_samples(const models::PaperState& paper,
                                       const markers::SheetLayout& layout, BulgeSamples source);

/// The estimate's parameters the controller uses for a source: the paper's edges of `paper`;
/// for edge nodes a local fit within +-60 mm of the highest node (docs/task.md).
BulgeParams bulge_params(BulgeSamples source, const markers::SheetSpec& paper, bool trusted_only);

}  // namespace papertrack::task
