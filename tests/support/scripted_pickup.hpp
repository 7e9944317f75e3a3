#pragma once
// The pick-up controller in a scripted world, for its tests, its benchmark and its integration
// test over DDS (ScriptedWorld alone): the sheet made
// analytically (paper_states.hpp), delivered as Paper3D at 15 Hz with 30 ms latency; a robot
// that moves its hands towards the commanded targets at bounded speed, stops fingertips on the
// table, raises a ridge when the right hand has closed, holds the sheet when the left hand has
// closed low, and lifts it with the hand. Flags let a test break each of these.

#include <Eigen/Geometry>
#include <algorithm>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "papertrack/robot/hand_geometry.hpp"
#include "papertrack/task/pickup_controller.hpp"
#include "support/paper_states.hpp"

namespace papertrack::testing {

using robot::HandSide;
using task::PickupConfig;
using task::PickupController;
using task::TaskTransition;

/// The active paths of a pick-up that succeeds at the first attempt, in order.
inline const std::vector<std::string> kPickupPath = {"pickup/wait_sheet",
                                                     "pickup/attempt/bulge/approach",
                                                     "pickup/attempt/bulge/lower",
                                                     "pickup/attempt/bulge/close",
                                                     "pickup/attempt/bulge/measure",
                                                     "pickup/attempt/pinch/pregrasp",
                                                     "pickup/attempt/pinch/descend",
                                                     "pickup/attempt/pinch/close",
                                                     "pickup/attempt/handover",
                                                     "pickup/attempt/lift",
                                                     "pickup/attempt/hold",
                                                     "pickup/succeeded"};

inline std::size_t side_index(HandSide side) {
  return side == HandSide::kLeft ? 0 : 1;
}

/// The world alone (sheet, robot and the Paper3D it yields), driven by RobotCommands: the part
/// an integration test plays over DDS against papertrack-task.
struct ScriptedWorld {
  explicit ScriptedWorld(task::PickupConfig c = {}) : config(c) {
    robot.hands.resize(2);
    for (HandSide side : {HandSide::kLeft, HandSide::kRight}) {
      robot::HandState& h = hand(side);
      h.hand = side;
      h.world_T_wrist.translation() =
          Eigen::Vector3d(0.4, side == HandSide::kLeft ? 0.3 : -0.3, 0.3);
      h.finger_opening_m = 0.08;
      h.fingertips.resize(geometry(side).fingertips.size());
    }
  }

  robot::HandState& hand(HandSide side) { return robot.hands[side_index(side)]; }
  const robot::HandGeometry& geometry(HandSide side) const {
    return side == HandSide::kLeft ? config.left_hand : config.right_hand;
  }

  // The scripted world ---------------------------------------------------------------------------
  SheetPlacement placement{{0.42, 0.02}, 0.4};
  HeightField shape = flat_sheet();
  bool paper_on = true;
  bool right_tip_blocked = false;  // the right hand's third fingertip never reports contact
  bool paper_stale = false;
  bool robot_on = true;
  bool robot_moves = true;
  bool bulge_forms = true;  // closing the right hand raises a ridge
  double bulge_height_m = 0.03;
  bool pinch_holds = true;    // a closed left hand holds the sheet
  bool sheet_follows = true;  // a held sheet rises with the left hand
  double paper_latency_s = 0.03;
  double paper_period_s = 1.0 / 15.0;

  // Kinematics: hands move towards their targets at the commanded speed (0.2 m/s by default),
  // fingers at 0.1 m/s; fingertips stop on the table.
  void move_hands(double dt) {
    for (const robot::HandCommand& c : targets) {
      robot::HandState& h = hand(c.hand);
      const robot::HandGeometry& g = geometry(c.hand);
      const double speed = c.max_speed_m_s > 0 ? c.max_speed_m_s : 0.2;
      Eigen::Vector3d target = c.world_T_wrist_target.translation();
      target.z() = std::max(target.z(), g.fingertip_radius_m + g.finger_length_m);  // the table
      const Eigen::Vector3d d = target - h.world_T_wrist.translation();
      const double step = std::min(d.norm(), speed * dt);
      if (d.norm() > 0) h.world_T_wrist.translation() += d.normalized() * step;
      h.world_T_wrist.linear() = c.world_T_wrist_target.linear();
      const double opening = std::clamp(c.finger_opening_m, g.min_opening_m, g.max_opening_m);
      h.finger_opening_m += std::clamp(opening - h.finger_opening_m, -0.1 * dt, 0.1 * dt);
      h.reached = (target - h.world_T_wrist.translation()).norm() < 1e-4;
    }
    for (HandSide side : {HandSide::kLeft, HandSide::kRight}) {
      robot::HandState& h = hand(side);
      const auto tips =
          robot::fingertips_in_world_m(geometry(side), h.world_T_wrist, h.finger_opening_m);
      for (std::size_t i = 0; i < tips.size(); ++i) {
        h.fingertips[i].position_m = tips[i];
        h.fingertips[i].in_contact = tips[i].z() <= geometry(side).fingertip_radius_m + 0.002;
        if (side == HandSide::kRight && i == 2 && right_tip_blocked)
          h.fingertips[i].in_contact = false;
      }
    }
  }

  void world(double) {
    robot::HandState& right = hand(HandSide::kRight);
    robot::HandState& left = hand(HandSide::kLeft);
    if (bulge_forms && right.finger_opening_m < config.bulge_open_m - 0.04 && !bulged) {
      bulged = true;
      ridge = raised_cosine_ridge(148.5, 150.0, bulge_height_m);
    }
    const double tip_z = left.world_T_wrist.translation().z() - config.left_hand.finger_length_m;
    const bool closed = left.finger_opening_m <= config.left_hand.min_opening_m + 0.002;
    left.holding = pinch_holds && closed && (left.holding || tip_z < 0.05);
    if (left.holding && !held) held_at_z = tip_z;
    held = left.holding;
    const double raise = held && sheet_follows ? std::max(0.0, tip_z - held_at_z) : 0.0;
    const HeightField base = bulged ? ridge : flat_sheet();
    shape = [base, raise](const Eigen::Vector2d& p) { return base(p) + raise; };
  }

  /// The world dt later: hands moved (unless robot_moves is false), the sheet after them.
  void advance(double dt) {
    if (robot_moves) move_hands(dt);
    world(dt);
  }
  /// The Paper3D due by now (paper_period_s apart, paper_latency_s old), or nothing.
  std::optional<models::PaperState> paper_due() {
    if (!paper_on || now < next_paper_s) return std::nullopt;
    next_paper_s = now + paper_period_s;
    models::PaperState paper = make_paper_state(placement, shape, now - paper_latency_s);
    paper.stale = paper_stale;
    if (paper_stale)
      paper.data_time_s = last_data_s;
    else
      last_data_s = paper.data_time_s;
    return paper;
  }
  /// A command's hands replace their targets.
  void apply(const robot::RobotCommand& command) {
    for (const robot::HandCommand& h : command.hands) {
      auto it = std::find_if(targets.begin(), targets.end(),
                             [&](const robot::HandCommand& t) { return t.hand == h.hand; });
      if (it == targets.end())
        targets.push_back(h);
      else
        *it = h;
    }
  }

  PickupConfig config;
  robot::RobotState robot;
  std::vector<robot::HandCommand> targets;
  double now = 0.0;
  double next_paper_s = 0.0;
  double last_data_s = 0.0;
  bool bulged = false, held = false;
  double held_at_z = 0.0;
  HeightField ridge = flat_sheet();
};

/// The world with the controller in the loop, stepped in simulated time.
struct ScriptedPickup : ScriptedWorld {
  explicit ScriptedPickup(task::PickupConfig c = {}) : ScriptedWorld(c), controller(c) {}

  std::function<void(ScriptedPickup&)> script;  // runs every step, before the samples are made

  void step(double dt = 0.01) {
    now += dt;
    if (script) script(*this);
    advance(dt);
    if (auto paper = paper_due()) {
      controller.on_paper(*paper, now);
      collect();
    }
    if (robot_on) {
      robot.time_s = now;
      controller.on_robot(robot, now);
      collect();
    }
    controller.on_tick(now);
    collect();
  }

  void collect() {
    if (auto c = controller.take_command()) {
      commands.push_back(*c);
      apply(*c);
    }
    for (TaskTransition& t : controller.take_transitions())
      transitions.push_back(std::move(t));
  }

  // Steps until a state whose path contains `path` has been entered (true; it may have been left
  // again within the same step) or max_s passes (false).
  bool run_until(const std::string& path, double max_s) {
    const double end = now + max_s;
    while (now < end) {
      const std::size_t seen = transitions.size();
      step();
      for (std::size_t i = seen; i < transitions.size(); ++i)
        if (robot::path_string(transitions[i].state).find(path) != std::string::npos) return true;
    }
    return false;
  }
  void run_for(double s) {
    const double end = now + s;
    while (now < end)
      step();
  }

  std::vector<std::string> leaves() const {
    std::vector<std::string> out;
    for (const TaskTransition& t : transitions)
      out.push_back(robot::path_string(t.state));
    return out;
  }
  const TaskTransition& last() const { return transitions.back(); }

  PickupController controller;
  std::vector<robot::RobotCommand> commands;
  std::vector<TaskTransition> transitions;
};

}  // namespace papertrack::testing
