// The pick-up state machine (docs/task.md has the tree). Boost.Statechart: every state is a
// class, its constructor the entry action and its destructor the exit action; custom reactions
// check the guards and return a transition, forward the event to the enclosing state, or drop
// it. Events carry no data: the machine keeps the newest PaperState and RobotState, which every
// guard reads.

#include "papertrack/task/pickup_controller.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <boost/mpl/list.hpp>
#include <boost/statechart/custom_reaction.hpp>
#include <boost/statechart/event.hpp>
#include <boost/statechart/state.hpp>
#include <boost/statechart/state_machine.hpp>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace papertrack::task {

namespace sc = boost::statechart;
namespace mpl = boost::mpl;
using robot::HandCommand;
using robot::HandSide;
using robot::HandState;

namespace {

std::string mm(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.0f mm", metres * 1e3);
  return text;
}
std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f s", s);
  return text;
}

constexpr std::size_t index_of(HandSide side) {
  return side == HandSide::kLeft ? 0 : 1;
}

struct EvPaper : sc::event<EvPaper> {};
struct EvRobot : sc::event<EvRobot> {};
struct EvTick : sc::event<EvTick> {};

// The states (tree in docs/task.md).
struct WaitSheet;
struct Attempt;
struct Bulge;
struct Approach;
struct Lower;
struct Close;
struct Measure;
struct Pinch;
struct PreGrasp;
struct Descend;
struct PinchClose;
struct HandOver;
struct Lift;
struct Hold;
struct Recover;
struct Abort;
struct Succeeded;
struct Failed;

// Where the left hand pinches: chosen in Measure, used by the Pinch states.
struct GraspPlan {
  Eigen::Vector3d pregrasp_centre_m = Eigen::Vector3d::Zero();  // fingertip centre
  Eigen::Vector3d pinch_centre_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d closing_dir = Eigen::Vector3d::UnitX();  // across the ridge
  double opening_m = 0.07;  // before closing: wider than the ridge at the pinch height
  int edge = 0;             // BulgeEstimate::edges index
};

struct Machine : sc::state_machine<Machine, WaitSheet> {
  explicit Machine(const PickupConfig& c)
      : config(c), layout(markers::SheetLayout::make(c.paper)) {}
  // The states' exit actions read the machine's members: leave them before the members go.
  ~Machine() { terminate(); }

  const PickupConfig& config;
  const markers::SheetLayout layout;

  // Inputs: the newest of each, and when it arrived.
  double now_s = 0.0;
  std::optional<models::PaperState> paper;
  std::optional<robot::RobotState> robot_state;
  double robot_arrival_s = 0.0;
  // Centre frames of the recent fresh updates (data_time_s, frame), for the stillness guard.
  std::deque<std::pair<double, Eigen::Isometry3d>> sheet_history;

  // Bookkeeping of the active path, read by PickupController after every event.
  std::vector<std::string> path;
  std::vector<double> entered_s;
  std::uint64_t entries = 0;
  std::string reason;
  std::string cause;
  int retries = 0;
  robot::TaskOutcome outcome = robot::TaskOutcome::kRunning;

  // The hands' current targets (re-sent periodically) and whether they changed.
  std::array<std::optional<HandCommand>, 2> targets;
  bool command_changed = false;

  // Task memory across states.
  Eigen::Isometry3d sheet_frame = Eigen::Isometry3d::Identity();  // at the approach
  std::optional<BulgeEstimate> bulge;
  GraspPlan grasp;

  void enter(const char* name) {
    path.emplace_back(name);
    entered_s.push_back(now_s);
    ++entries;
  }
  void leave() {
    path.pop_back();
    entered_s.pop_back();
  }

  const robot::HandGeometry& geometry(HandSide side) const {
    return side == HandSide::kLeft ? config.left_hand : config.right_hand;
  }
  const HandState* hand(HandSide side) const {
    if (!robot_state) return nullptr;
    for (const HandState& h : robot_state->hands)
      if (h.hand == side) return &h;
    return nullptr;
  }
  bool robot_fresh() const {
    return robot_state && now_s - robot_arrival_s <= config.robot_stale_after_s &&
           hand(HandSide::kLeft) && hand(HandSide::kRight);
  }
  double paper_age_s() const {
    return paper && paper->initialised ? now_s - paper->data_time_s
                                       : std::numeric_limits<double>::infinity();
  }
  // A PaperState a decision may use: initialised, from data of this update, recent.
  bool paper_fresh() const {
    return paper && paper->initialised && !paper->stale && paper_age_s() <= config.fresh_within_s;
  }
  bool sheet_still() const {
    if (sheet_history.empty()) return false;
    const auto& [newest_s, newest] = sheet_history.back();
    if (sheet_history.front().first > newest_s - config.still_window_s) return false;
    for (const auto& [t, frame] : sheet_history) {
      if (t < newest_s - config.still_window_s) continue;
      if ((frame.translation() - newest.translation()).norm() > config.still_translation_m)
        return false;
      if (Eigen::AngleAxisd(frame.linear().transpose() * newest.linear()).angle() >
          config.still_rotation_rad)
        return false;
    }
    return true;
  }
  double sheet_top_m() const {
    double top = -std::numeric_limits<double>::infinity();
    if (paper)
      for (const Eigen::Vector3d& n : paper->surface.nodes_m)
        top = std::max(top, n.z());
    return top;
  }

  void command(const HandCommand& c) {
    targets[index_of(c.hand)] = c;
    command_changed = true;
  }
  // The wrist at its target (position, orientation) with the fingers at theirs.
  bool at_target(HandSide side) const {
    const HandState* h = hand(side);
    const auto& target = targets[index_of(side)];
    if (!h || !target) return false;
    const robot::HandGeometry& g = geometry(side);
    const double opening = std::clamp(target->finger_opening_m, g.min_opening_m, g.max_opening_m);
    const double angle = Eigen::AngleAxisd(h->world_T_wrist.linear().transpose() *
                                           target->world_T_wrist_target.linear())
                             .angle();
    return (h->world_T_wrist.translation() - target->world_T_wrist_target.translation()).norm() <=
               config.reach_tolerance_m &&
           std::abs(h->finger_opening_m - opening) <= config.opening_tolerance_m && angle <= 0.05;
  }
  bool all_touch(HandSide side) const {
    const HandState* h = hand(side);
    if (!h || h->fingertips.size() != geometry(side).fingertips.size()) return false;
    return std::all_of(h->fingertips.begin(), h->fingertips.end(),
                       [](const robot::FingertipState& f) { return f.in_contact; });
  }
  bool any_touch(HandSide side) const {
    const HandState* h = hand(side);
    return h && std::any_of(h->fingertips.begin(), h->fingertips.end(),
                            [](const robot::FingertipState& f) { return f.in_contact; });
  }
  bool holding(HandSide side) const {
    const HandState* h = hand(side);
    return h && h->holding;
  }
  // Both hands up and open from where they are: the safe retreat. False when no RobotState has
  // said where the hands are yet.
  bool retreat() {
    if (!robot_state) return false;
    for (HandSide side : {HandSide::kLeft, HandSide::kRight}) {
      const HandState* h = hand(side);
      if (!h) continue;
      HandCommand c;
      c.hand = side;
      c.world_T_wrist_target = h->world_T_wrist;
      const double z = h->world_T_wrist.translation().z();
      c.world_T_wrist_target.translation().z() =
          std::max(z + config.retreat_rise_m, config.retreat_min_height_m);
      c.finger_opening_m = geometry(side).max_opening_m;
      c.stiffness = 1.0;
      c.max_speed_m_s = config.retreat_speed_m_s;
      command(c);
    }
    return true;
  }
};

// What every state shares: entry/exit bookkeeping, its time, and the two ways out of a failure.
template <class Derived, class Context, class Inner = mpl::list<>>
struct Node : sc::state<Derived, Context, Inner> {
  using Base = sc::state<Derived, Context, Inner>;
  Node(typename Base::my_context ctx, const char* name) : Base(ctx) {
    m().enter(name);
    entered_s = m().now_s;
  }
  ~Node() { m().leave(); }

  Machine& m() { return this->outermost_context(); }
  const PickupConfig& cfg() { return m().config; }
  double in_state_s() { return m().now_s - entered_s; }

  template <class Target>
  sc::result to(std::string why) {
    m().reason = std::move(why);
    return this->template transit<Target>();
  }
  // Retry from Target while retries are left, otherwise abort with `why` as the cause.
  template <class Target>
  sc::result retry(const std::string& why) {
    if (m().retries < cfg().max_retries) {
      ++m().retries;
      m().reason = why + " (retry " + std::to_string(m().retries) + " of " +
                   std::to_string(cfg().max_retries) + ")";
      return this->template transit<Target>();
    }
    return fail_task(why + " (no retries left)");
  }
  sc::result fail_task(const std::string& why) {
    m().cause = why;
    m().reason = why;
    return this->template transit<Abort>();
  }

  double entered_s = 0.0;
};

// --- Waiting for a sheet ---------------------------------------------------------------------

struct WaitSheet : Node<WaitSheet, Machine> {
  using reactions = mpl::list<sc::custom_reaction<EvPaper>, sc::custom_reaction<EvRobot>,
                              sc::custom_reaction<EvTick>>;
  explicit WaitSheet(my_context ctx) : Node(ctx, "wait_sheet") {}
  sc::result react(const EvPaper&) { return decide(); }
  sc::result react(const EvRobot&) { return decide(); }
  sc::result react(const EvTick&) { return decide(); }
  sc::result decide();
};

// --- One attempt: bulge, pinch, hand over, lift, hold -----------------------------------------

struct Attempt : Node<Attempt, Machine, Bulge> {
  using reactions = mpl::list<sc::custom_reaction<EvTick>>;
  explicit Attempt(my_context ctx) : Node(ctx, "attempt") {}
  // What any state of an attempt fails on (its leaf forwards ticks it does not act on).
  sc::result react(const EvTick&);
};

struct Bulge : Node<Bulge, Attempt, Approach> {
  explicit Bulge(my_context ctx) : Node(ctx, "bulge") {}
};

struct Approach : Node<Approach, Bulge> {
  using reactions = mpl::list<sc::custom_reaction<EvRobot>, sc::custom_reaction<EvTick>>;
  explicit Approach(my_context ctx);
  sc::result react(const EvRobot&);
  sc::result react(const EvTick&);
};

struct Lower : Node<Lower, Bulge> {
  using reactions = mpl::list<sc::custom_reaction<EvRobot>, sc::custom_reaction<EvTick>>;
  explicit Lower(my_context ctx);
  sc::result react(const EvRobot&);
  sc::result react(const EvTick&);
};

struct Close : Node<Close, Bulge> {
  using reactions = mpl::list<sc::custom_reaction<EvRobot>, sc::custom_reaction<EvTick>>;
  explicit Close(my_context ctx);
  sc::result react(const EvRobot&);
  sc::result react(const EvTick&);
  void command_at(double s);  // the coordinated close at progress s in [0, 1]
  double progress();
  double start_z_m = 0.0;
  double start_opening_m = 0.0;
  Eigen::Isometry3d start_wrist = Eigen::Isometry3d::Identity();
};

struct Measure : Node<Measure, Bulge> {
  using reactions = mpl::list<sc::custom_reaction<EvPaper>, sc::custom_reaction<EvTick>>;
  explicit Measure(my_context ctx) : Node(ctx, "measure") {}
  sc::result react(const EvPaper&);
  sc::result react(const EvTick&);
};

struct Pinch : Node<Pinch, Attempt, PreGrasp> {
  explicit Pinch(my_context ctx) : Node(ctx, "pinch") {}
};

struct PreGrasp : Node<PreGrasp, Pinch> {
  using reactions = mpl::list<sc::custom_reaction<EvRobot>, sc::custom_reaction<EvTick>>;
  explicit PreGrasp(my_context ctx);
  sc::result react(const EvRobot&);
  sc::result react(const EvTick&);
};

struct Descend : Node<Descend, Pinch> {
  using reactions = mpl::list<sc::custom_reaction<EvRobot>, sc::custom_reaction<EvTick>>;
  explicit Descend(my_context ctx);
  sc::result react(const EvRobot&);
  sc::result react(const EvTick&);
};

struct PinchClose : Node<PinchClose, Pinch> {
  using reactions = mpl::list<sc::custom_reaction<EvRobot>, sc::custom_reaction<EvTick>>;
  explicit PinchClose(my_context ctx);
  sc::result react(const EvRobot&);
  sc::result react(const EvTick&);
};

struct HandOver : Node<HandOver, Attempt> {
  using reactions = mpl::list<sc::custom_reaction<EvRobot>, sc::custom_reaction<EvTick>>;
  explicit HandOver(my_context ctx);
  sc::result react(const EvRobot&);
  sc::result react(const EvTick&);
};

struct Lift : Node<Lift, Attempt> {
  using reactions = mpl::list<sc::custom_reaction<EvPaper>, sc::custom_reaction<EvRobot>,
                              sc::custom_reaction<EvTick>>;
  explicit Lift(my_context ctx);
  sc::result react(const EvPaper&);
  sc::result react(const EvRobot&);
  sc::result react(const EvTick&);
  double hand_start_z_m = 0.0;
  double sheet_start_top_m = 0.0;
};

struct Hold : Node<Hold, Attempt> {
  using reactions = mpl::list<sc::custom_reaction<EvPaper>, sc::custom_reaction<EvRobot>,
                              sc::custom_reaction<EvTick>>;
  explicit Hold(my_context ctx) : Node(ctx, "hold") {}
  sc::result react(const EvPaper&);
  sc::result react(const EvRobot&);
  sc::result react(const EvTick&);
};

// --- Failures and the end -----------------------------------------------------------------------

// Both hands up and open, then wait for a still sheet again.
struct Recover : Node<Recover, Machine> {
  using reactions = mpl::list<sc::custom_reaction<EvRobot>, sc::custom_reaction<EvTick>>;
  explicit Recover(my_context ctx) : Node(ctx, "recover") { retreating = m().retreat(); }
  bool retreating = false;  // false until a RobotState says where the hands are
  sc::result react(const EvRobot&);
  sc::result react(const EvTick&);
};

// Both hands up and open, then fail.
struct Abort : Node<Abort, Machine> {
  using reactions = mpl::list<sc::custom_reaction<EvRobot>, sc::custom_reaction<EvTick>>;
  explicit Abort(my_context ctx) : Node(ctx, "abort") { retreating = m().retreat(); }
  bool retreating = false;  // false until a RobotState says where the hands are
  sc::result react(const EvRobot&);
  sc::result react(const EvTick&);
};

struct Succeeded : Node<Succeeded, Machine> {
  explicit Succeeded(my_context ctx) : Node(ctx, "succeeded") {
    m().outcome = robot::TaskOutcome::kSucceeded;
  }
};

struct Failed : Node<Failed, Machine> {
  explicit Failed(my_context ctx) : Node(ctx, "failed") {
    m().outcome = robot::TaskOutcome::kFailed;
  }
};

// --- Guards and actions ------------------------------------------------------------------------

sc::result WaitSheet::decide() {
  Machine& mc = m();
  if (in_state_s() > cfg().wait_sheet_timeout_s)
    return fail_task("no tracked still sheet within " + seconds(cfg().wait_sheet_timeout_s));
  // A hand that touches or holds something before any attempt was left there (by a controller
  // that died mid-task and was restarted): both hands up and open before anything else.
  if (mc.robot_fresh())
    for (HandSide side : {HandSide::kLeft, HandSide::kRight})
      if (mc.any_touch(side) || mc.holding(side))
        return retry<Recover>(std::string(side == HandSide::kLeft ? "left" : "right") +
                              " hand at the sheet before an attempt (left by an earlier "
                              "controller?): both hands retreat first");
  if (!mc.paper_fresh()) return discard_event();
  if (mc.paper->face_up == markers::Face::kBack) return fail_task("sheet face down");
  // Lying on the table (front normal within 30 degrees of up): the hand's approach is from above.
  const bool lying =
      mc.paper->world_T_sheet.linear()(2, 2) >= std::cos(30.0 * std::numbers::pi / 180.0);
  if (!lying || !mc.sheet_still() || !mc.robot_fresh()) return discard_event();
  return to<Approach>("sheet tracked, still for " + seconds(cfg().still_window_s) +
                      ", face up; Paper3D " + std::to_string(std::lround(mc.paper_age_s() * 1e3)) +
                      " ms old");
}

sc::result Attempt::react(const EvTick&) {
  Machine& mc = m();
  if (!mc.robot_fresh()) return fail_task("robot state lost");
  // A target the driver had to clamp into its workspace will not be reached where it was meant:
  // try again from the start (the sheet may have to be approached otherwise), not on regardless.
  for (HandSide side : {HandSide::kLeft, HandSide::kRight}) {
    const robot::HandState* h = mc.hand(side);
    if (h && (h->faults & robot::kTargetUnreachable))
      return retry<Recover>(std::string(side == HandSide::kLeft ? "left" : "right") +
                            " hand's target out of its reach (the driver clamped it)");
  }
  if (mc.paper_age_s() > cfg().stale_after_s)
    return retry<Recover>("sheet lost: Paper3D older than " + seconds(cfg().stale_after_s));
  return discard_event();
}

Approach::Approach(my_context ctx) : Node(ctx, "approach") {
  Machine& mc = m();
  mc.sheet_frame = mc.paper->world_T_sheet;
  const robot::HandGeometry& g = cfg().right_hand;
  const Eigen::Vector3d centre =
      mc.sheet_frame.translation() +
      Eigen::Vector3d(0, 0, cfg().approach_clearance_m + g.fingertip_radius_m);
  HandCommand c;
  c.hand = HandSide::kRight;
  // Fingers spread along the sheet's long axis (its x): closing pushes the paper together along
  // it, so that the ridge forms across the sheet, from long edge to long edge.
  c.world_T_wrist_target = robot::wrist_for_fingertips(g, centre, mc.sheet_frame.linear().col(0));
  c.finger_opening_m = cfg().bulge_open_m;
  c.max_speed_m_s = cfg().approach_speed_m_s;
  mc.command(c);
}
sc::result Approach::react(const EvRobot&) {
  if (m().at_target(HandSide::kRight)) return to<Lower>("right hand above the sheet's centre");
  return discard_event();
}
sc::result Approach::react(const EvTick&) {
  if (in_state_s() > cfg().approach_timeout_s)
    return retry<Recover>("approach timed out after " + seconds(cfg().approach_timeout_s));
  return forward_event();
}

Lower::Lower(my_context ctx) : Node(ctx, "lower") {
  Machine& mc = m();
  HandCommand c = *mc.targets[index_of(HandSide::kRight)];
  const double tip_z = mc.sheet_frame.translation().z() + cfg().right_hand.fingertip_radius_m -
                       cfg().lower_overshoot_m;
  c.world_T_wrist_target.translation().z() = tip_z + cfg().right_hand.finger_length_m;
  c.max_speed_m_s = cfg().lower_speed_m_s;
  mc.command(c);
}
sc::result Lower::react(const EvRobot&) {
  Machine& mc = m();
  if (!mc.all_touch(HandSide::kRight)) return discard_event();
  // Stop where the fingertips touched, pressing bulge_press_m into the sheet: "touch" is
  // reported from a contact margin above the surface, and friction needs a normal force (a
  // fingertip that only touches drags nothing along: docs/robot_sim.md, "Contact and friction").
  HandCommand c = *mc.targets[index_of(HandSide::kRight)];
  const double press_tip_z =
      mc.sheet_frame.translation().z() + cfg().right_hand.fingertip_radius_m - cfg().bulge_press_m;
  c.world_T_wrist_target.translation() = mc.hand(HandSide::kRight)->world_T_wrist.translation();
  c.world_T_wrist_target.translation().z() = std::min(
      c.world_T_wrist_target.translation().z(), press_tip_z + cfg().right_hand.finger_length_m);
  mc.command(c);
  return to<Close>("all " + std::to_string(cfg().right_hand.fingertips.size()) +
                   " right fingertips touch");
}
sc::result Lower::react(const EvTick&) {
  if (in_state_s() > cfg().lower_timeout_s)
    return retry<Recover>("the right fingertips did not all touch within " +
                          seconds(cfg().lower_timeout_s));
  return forward_event();
}

Close::Close(my_context ctx) : Node(ctx, "close") {
  const HandCommand& c = *m().targets[index_of(HandSide::kRight)];
  start_wrist = c.world_T_wrist_target;  // pressing (Lower): friction needs a normal force
  start_opening_m = c.finger_opening_m;
  command_at(0.0);
}
double Close::progress() {
  return std::clamp(in_state_s() / cfg().bulge_close_s, 0.0, 1.0);
}
void Close::command_at(double s) {
  // Coordinated: the opening shrinks and the wrist rises in proportion, so that the fingertips
  // keep dragging the paper together while the ridge between them has room to rise.
  HandCommand c = *m().targets[index_of(HandSide::kRight)];
  c.world_T_wrist_target = start_wrist;
  c.world_T_wrist_target.translation().z() += s * cfg().bulge_rise_m;
  c.finger_opening_m = start_opening_m + s * (cfg().bulge_closed_m - start_opening_m);
  c.max_speed_m_s = cfg().bulge_speed_m_s;
  m().command(c);
}
sc::result Close::react(const EvRobot&) {
  if (progress() >= 1.0 && m().at_target(HandSide::kRight))
    return to<Measure>("fingers closed to " + mm(cfg().bulge_closed_m) + ", wrist raised " +
                       mm(cfg().bulge_rise_m));
  return discard_event();
}
sc::result Close::react(const EvTick&) {
  if (in_state_s() > cfg().close_timeout_s)
    return retry<Recover>("closing the right hand timed out after " +
                          seconds(cfg().close_timeout_s));
  command_at(progress());
  return forward_event();
}

sc::result Measure::react(const EvPaper&) {
  Machine& mc = m();
  // Only a model made from images captured after the hand stopped shows the bulge as it is.
  if (!mc.paper->initialised || mc.paper->stale || mc.paper->data_time_s < entered_s)
    return discard_event();
  const BulgeParams params =
      bulge_params(cfg().bulge_samples, cfg().paper, cfg().bulge_trusted_only);
  const std::vector<SheetSample> samples = bulge_samples(*mc.paper, mc.layout, cfg().bulge_samples);
  const BulgeEstimate bulge = estimate_bulge(samples, params);
  mc.bulge = bulge;
  if (!bulge.valid) return retry<Recover>("bulge not measurable: " + bulge.reason);
  if (bulge.bulge_height_m < cfg().min_bulge_height_m)
    return retry<Recover>("bulge too small: " + mm(bulge.bulge_height_m) + " < " +
                          mm(cfg().min_bulge_height_m));
  // The left hand pinches at the edge nearest it, closing across the ridge (horizontally).
  const Eigen::Vector3d left = mc.hand(HandSide::kLeft)->world_T_wrist.translation();
  auto horizontal = [](Eigen::Vector3d v) {
    v.z() = 0.0;
    return v;
  };
  const int edge = horizontal(bulge.grasp_points_m[0] - left).norm() <=
                           horizontal(bulge.grasp_points_m[1] - left).norm()
                       ? 0
                       : 1;
  const Eigen::Vector3d ridge = horizontal(bulge.ridge_direction);
  if (ridge.norm() < 0.5) return retry<Recover>("the ridge does not run across the table");
  const Eigen::Vector3d inward = (edge == 0 ? ridge : Eigen::Vector3d(-ridge)).normalized();
  GraspPlan& plan = mc.grasp;
  plan.edge = edge;
  const Eigen::Vector3d top = bulge.grasp_points_m[static_cast<std::size_t>(edge)];
  plan.closing_dir = Eigen::Vector3d::UnitZ().cross(inward).normalized();
  plan.pinch_centre_m = top + cfg().pinch_inset_m * inward;
  plan.pinch_centre_m.z() =
      std::max(cfg().pinch_min_height_m, cfg().pinch_height_fraction * top.z());
  // Open wide enough that the fingertips come down beside the ridge, not on its flanks (a
  // fingertip landing on the ridge pushes it flat instead of squeezing it), centred on the part
  // of the ridge that stands above the pinch height, as the tracked model has it.
  std::vector<SheetSample> surface;
  surface.reserve(mc.paper->surface.nodes_m.size());
  for (std::size_t i = 0; i < mc.paper->surface.nodes_m.size(); ++i)
    surface.push_back({mc.paper->surface.paper_mm[i], mc.paper->surface.nodes_m[i], true});
  // The span at the height of the fingertips' lowest points: their whole spheres clear it.
  const double tip_bottom_m = plan.pinch_centre_m.z() - cfg().left_hand.fingertip_radius_m;
  const RidgeSpan span = ridge_span(surface, plan.pinch_centre_m, plan.closing_dir, tip_bottom_m,
                                    cfg().pinch_band_m, 0.5 * cfg().left_hand.max_opening_m);
  if (!span.valid)
    return retry<Recover>("the ridge does not reach " + mm(tip_bottom_m) +
                          " above the table at the grasp point");
  plan.pinch_centre_m += 0.5 * (span.low_m + span.high_m) * plan.closing_dir;
  const double needed_m = (span.high_m - span.low_m) +
                          2.0 * (cfg().left_hand.fingertip_radius_m + cfg().pinch_clearance_m);
  if (needed_m > cfg().left_hand.max_opening_m)
    return retry<Recover>("the ridge is " + mm(span.high_m - span.low_m) +
                          " wide at the fingertips' height: wider than the left hand opens");
  plan.opening_m = std::max(cfg().pinch_open_m, needed_m);
  plan.pregrasp_centre_m = plan.pinch_centre_m;
  plan.pregrasp_centre_m.z() =
      top.z() + cfg().pregrasp_clearance_m + cfg().left_hand.fingertip_radius_m;
  return to<PreGrasp>("bulge " + mm(bulge.bulge_height_m) + " high, grasp at the paper edge x=" +
                      std::to_string(edge == 0 ? 0 : static_cast<int>(cfg().paper.width_mm)) +
                      " mm");
}
sc::result Measure::react(const EvTick&) {
  if (in_state_s() > cfg().measure_timeout_s)
    return retry<Recover>("no fresh Paper3D of the bulge within " +
                          seconds(cfg().measure_timeout_s));
  return forward_event();
}

namespace {
HandCommand left_at(const Machine& mc, const Eigen::Vector3d& centre, double opening_m,
                    double speed_m_s) {
  HandCommand c;
  c.hand = HandSide::kLeft;
  c.world_T_wrist_target =
      robot::wrist_for_fingertips(mc.config.left_hand, centre, mc.grasp.closing_dir);
  c.finger_opening_m = opening_m;
  c.max_speed_m_s = speed_m_s;
  return c;
}
}  // namespace

PreGrasp::PreGrasp(my_context ctx) : Node(ctx, "pregrasp") {
  m().command(
      left_at(m(), m().grasp.pregrasp_centre_m, m().grasp.opening_m, cfg().approach_speed_m_s));
}
sc::result PreGrasp::react(const EvRobot&) {
  if (m().at_target(HandSide::kLeft)) return to<Descend>("left hand above the grasp point");
  return discard_event();
}
sc::result PreGrasp::react(const EvTick&) {
  if (in_state_s() > cfg().pregrasp_timeout_s)
    return retry<Recover>("pre-grasp timed out after " + seconds(cfg().pregrasp_timeout_s));
  return forward_event();
}

Descend::Descend(my_context ctx) : Node(ctx, "descend") {
  m().command(left_at(m(), m().grasp.pinch_centre_m, m().grasp.opening_m, cfg().pinch_speed_m_s));
}
sc::result Descend::react(const EvRobot&) {
  if (m().at_target(HandSide::kLeft))
    return to<PinchClose>("left fingertips either side of the ridge");
  return discard_event();
}
sc::result Descend::react(const EvTick&) {
  if (in_state_s() > cfg().descend_timeout_s)
    return retry<Recover>("descent to the grasp timed out after " +
                          seconds(cfg().descend_timeout_s));
  return forward_event();
}

PinchClose::PinchClose(my_context ctx) : Node(ctx, "close") {
  m().command(
      left_at(m(), m().grasp.pinch_centre_m, cfg().left_hand.min_opening_m, cfg().pinch_speed_m_s));
}
sc::result PinchClose::react(const EvRobot&) {
  if (m().holding(HandSide::kLeft)) return to<HandOver>("left hand holds the sheet");
  return discard_event();
}
sc::result PinchClose::react(const EvTick&) {
  // The right hand still holds the bulge: pinch again from the pre-grasp.
  if (in_state_s() > cfg().pinch_timeout_s)
    return retry<PreGrasp>("pinch slipped: left hand not holding after " +
                           seconds(cfg().pinch_timeout_s));
  return forward_event();
}

HandOver::HandOver(my_context ctx) : Node(ctx, "handover") {
  // The right hand yields (low stiffness) and rises while opening, so that it lets go of the
  // paper without pulling it out of the pinch.
  HandCommand c = *m().targets[index_of(HandSide::kRight)];
  c.world_T_wrist_target.translation().z() += cfg().handover_rise_m;
  c.finger_opening_m = cfg().bulge_open_m;
  c.stiffness = cfg().handover_stiffness;
  c.max_speed_m_s = cfg().handover_speed_m_s;
  m().command(c);
}
sc::result HandOver::react(const EvRobot&) {
  Machine& mc = m();
  if (!mc.holding(HandSide::kLeft)) return retry<Recover>("pinch slipped during the hand-over");
  if (mc.at_target(HandSide::kRight) && !mc.any_touch(HandSide::kRight))
    return to<Lift>("right hand released and " + mm(cfg().handover_rise_m) + " up");
  return discard_event();
}
sc::result HandOver::react(const EvTick&) {
  if (in_state_s() > cfg().handover_timeout_s)
    return retry<Recover>("hand-over timed out after " + seconds(cfg().handover_timeout_s));
  return forward_event();
}

Lift::Lift(my_context ctx) : Node(ctx, "lift") {
  Machine& mc = m();
  hand_start_z_m = mc.hand(HandSide::kLeft)->world_T_wrist.translation().z();
  sheet_start_top_m = mc.sheet_top_m();
  HandCommand c = *mc.targets[index_of(HandSide::kLeft)];
  c.world_T_wrist_target.translation().z() = cfg().lift_height_m + cfg().left_hand.finger_length_m;
  if (cfg().present_sheet) {
    // Carry the sheet to where the cameras see its hanging faces, turned so that they face them.
    c.world_T_wrist_target.translation().x() = cfg().present_x_m;
    c.world_T_wrist_target.translation().y() = cfg().present_y_m;
    const Eigen::Matrix3d r = mc.hand(HandSide::kLeft)->world_T_wrist.linear();
    const double across = std::atan2(r(1, 0), r(0, 0));  // the fingers close along wrist x
    const double turn = std::remainder(cfg().present_face_yaw_rad - across, std::numbers::pi);
    c.world_T_wrist_target.linear() = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * r;
  }
  c.max_speed_m_s = cfg().lift_speed_m_s;
  mc.command(c);
}
sc::result Lift::react(const EvPaper&) {
  Machine& mc = m();
  if (!mc.paper->initialised || mc.paper->stale) return discard_event();
  const double hand_rise =
      mc.hand(HandSide::kLeft)->world_T_wrist.translation().z() - hand_start_z_m;
  const double sheet_rise = mc.sheet_top_m() - sheet_start_top_m;
  if (hand_rise > cfg().follow_slack_m &&
      sheet_rise < cfg().follow_fraction * hand_rise - cfg().follow_slack_m)
    return retry<Recover>("pinch slipped: the tracked sheet rose " + mm(sheet_rise) +
                          " of the hand's " + mm(hand_rise));
  return discard_event();
}
sc::result Lift::react(const EvRobot&) {
  Machine& mc = m();
  if (!mc.holding(HandSide::kLeft)) return retry<Recover>("pinch slipped while lifting");
  if (mc.at_target(HandSide::kLeft))
    return to<Hold>("lifted to " + mm(cfg().lift_height_m) +
                    (cfg().present_sheet ? " where the cameras see it" : ""));
  return discard_event();
}
sc::result Lift::react(const EvTick&) {
  if (in_state_s() > cfg().lift_timeout_s)
    return retry<Recover>("lift timed out after " + seconds(cfg().lift_timeout_s));
  return forward_event();
}

sc::result Hold::react(const EvPaper&) {
  Machine& mc = m();
  if (!mc.paper->initialised || mc.paper->stale) return discard_event();
  const double pinch_z =
      mc.hand(HandSide::kLeft)->world_T_wrist.translation().z() - cfg().left_hand.finger_length_m;
  if (mc.sheet_top_m() < pinch_z - cfg().hold_tolerance_m)
    return retry<Recover>("sheet slipped while holding: its top " + mm(pinch_z - mc.sheet_top_m()) +
                          " below the pinch");
  return discard_event();
}
sc::result Hold::react(const EvRobot&) {
  if (!m().holding(HandSide::kLeft)) return retry<Recover>("pinch slipped while holding");
  return discard_event();
}
sc::result Hold::react(const EvTick&) {
  if (in_state_s() >= cfg().hold_s) return to<Succeeded>("held for " + seconds(cfg().hold_s));
  return forward_event();
}

sc::result Recover::react(const EvRobot&) {
  if (!retreating) retreating = m().retreat();
  if (m().at_target(HandSide::kLeft) && m().at_target(HandSide::kRight))
    return to<WaitSheet>("both hands up and open");
  return discard_event();
}
sc::result Recover::react(const EvTick&) {
  if (!m().robot_fresh()) return fail_task("robot state lost");
  if (in_state_s() > cfg().retreat_timeout_s)
    return fail_task("retreat before a retry timed out after " + seconds(cfg().retreat_timeout_s));
  return discard_event();
}

sc::result Abort::react(const EvRobot&) {
  if (!retreating) retreating = m().retreat();
  if (m().at_target(HandSide::kLeft) && m().at_target(HandSide::kRight))
    return to<Failed>("both hands up and open");
  return discard_event();
}
sc::result Abort::react(const EvTick&) {
  if (in_state_s() > cfg().retreat_timeout_s)
    return to<Failed>("retreat timed out after " + seconds(cfg().retreat_timeout_s));
  return discard_event();
}

}  // namespace

// --- The controller ----------------------------------------------------------------------------

void PickupConfig::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("PickupConfig: ") + name + " must be > 0");
  };
  positive(stale_after_s, "stale_after_s");
  positive(fresh_within_s, "fresh_within_s");
  positive(still_window_s, "still_window_s");
  positive(still_translation_m, "still_translation_m");
  positive(still_rotation_rad, "still_rotation_rad");
  positive(robot_stale_after_s, "robot_stale_after_s");
  positive(approach_speed_m_s, "approach_speed_m_s");
  positive(lower_speed_m_s, "lower_speed_m_s");
  positive(bulge_close_s, "bulge_close_s");
  positive(min_bulge_height_m, "min_bulge_height_m");
  positive(hold_s, "hold_s");
  for (const auto& [v, name] :
       {std::pair{present_x_m, "present_x_m"}, std::pair{present_y_m, "present_y_m"},
        std::pair{present_face_yaw_rad, "present_face_yaw_rad"}})
    if (!std::isfinite(v))
      throw std::invalid_argument(std::string("PickupConfig: ") + name + " must be finite");
  positive(reach_tolerance_m, "reach_tolerance_m");
  positive(opening_tolerance_m, "opening_tolerance_m");
  positive(command_period_s, "command_period_s");
  for (double t : {wait_sheet_timeout_s, approach_timeout_s, lower_timeout_s, close_timeout_s,
                   measure_timeout_s, pregrasp_timeout_s, descend_timeout_s, pinch_timeout_s,
                   handover_timeout_s, lift_timeout_s, retreat_timeout_s})
    positive(t, "a state timeout");
  if (close_timeout_s <= bulge_close_s)
    throw std::invalid_argument("PickupConfig: close_timeout_s must exceed bulge_close_s");
  if (fresh_within_s > stale_after_s)
    throw std::invalid_argument("PickupConfig: fresh_within_s must not exceed stale_after_s");
  if (!(bulge_rise_m >= 0.0))
    throw std::invalid_argument("PickupConfig: bulge_rise_m must be >= 0");
  if (max_retries < 0) throw std::invalid_argument("PickupConfig: max_retries must be >= 0");
  if (!(bulge_press_m >= 0.0 && bulge_press_m < lower_overshoot_m))
    throw std::invalid_argument("PickupConfig: bulge_press_m must be in [0, lower_overshoot_m)");
  if (!(bulge_closed_m < bulge_open_m))
    throw std::invalid_argument("PickupConfig: bulge_closed_m must be below bulge_open_m");
  if (right_hand.fingertips.empty() || left_hand.fingertips.empty())
    throw std::invalid_argument("PickupConfig: a hand without fingertips");
}

std::vector<SheetSample> bulge_samples(const models::PaperState& paper,
                                       const markers::SheetLayout& layout, BulgeSamples source) {
  std::vector<SheetSample> samples;
  if (source == BulgeSamples::kMarkerCentres) {
    samples.reserve(paper.markers.size());
    for (const models::MarkerState& marker : paper.markers) {
      const markers::PlacedMarker* placed = layout.find(marker.id);
      if (!placed) continue;
      samples.push_back({Eigen::Vector2d(placed->center_mm.x, placed->center_mm.y),
                         marker.world_T_marker.translation(), marker.seen});
    }
    return samples;
  }
  const models::SurfaceGrid& grid = paper.surface;
  if (grid.cols < 2 || grid.rows < 1 || grid.nodes_m.size() != grid.paper_mm.size() ||
      grid.nodes_m.size() != static_cast<std::size_t>(grid.cols) * grid.rows)
    return samples;
  for (int r = 0; r < grid.rows; ++r)
    for (int c : {0, grid.cols - 1}) {
      const std::size_t i = static_cast<std::size_t>(r) * grid.cols + c;
      samples.push_back({grid.paper_mm[i], grid.nodes_m[i], true});
    }
  return samples;
}

BulgeParams bulge_params(BulgeSamples source, const markers::SheetSpec& paper, bool trusted_only) {
  BulgeParams params;
  params.paper_edge_low_x_mm = 0.0;
  params.paper_edge_high_x_mm = paper.width_mm;
  params.trusted_only = trusted_only;
  // 25 nodes per edge at ~12 mm: a 4th-order polynomial through the +-60 mm about the highest
  // follows a ridge from ~120 mm wide up; marker centres (6 per edge) need the whole edge.
  if (source == BulgeSamples::kEdgeNodes) params.fit_half_window_mm = 60.0;
  return params;
}

struct PickupController::Impl {
  explicit Impl(PickupConfig c) : config(std::move(c)), machine((config.validate(), config)) {}

  void dispatch(const sc::event_base& event, const char* name, double now_s) {
    if (!std::isfinite(now_s))
      throw std::invalid_argument("PickupController: event time is not finite");
    machine.now_s = now_s;
    machine.reason.clear();
    if (!started) {
      started = true;
      machine.initiate();
      record("start", "", now_s, "the task starts");
    }
    const std::string from = robot::path_string(state);
    const double from_entered_s = machine.entered_s.back();
    const std::uint64_t entries = machine.entries;
    machine.process_event(event);
    if (machine.entries != entries) record(name, from, from_entered_s, machine.reason);

    state.time_s = now_s;
    state.time_in_state_s = now_s - machine.entered_s.back();
    if (machine.command_changed || (std::string_view(name) == "tick" && last_sent_s &&
                                    now_s - *last_sent_s >= config.command_period_s - 1e-9))
      emit(now_s);
  }

  void record(const char* event, const std::string& from, double from_entered_s,
              const std::string& reason) {
    state.time_s = machine.now_s;
    state.active_path = {"pickup"};  // the machine's root, which Machine::path leaves out
    state.active_path.insert(state.active_path.end(), machine.path.begin(), machine.path.end());
    state.leaf_state = machine.path.back();
    state.time_in_state_s = 0.0;
    state.last_event = event;
    state.reason = reason;
    ++state.transitions;
    state.retries = static_cast<std::uint32_t>(machine.retries);
    state.outcome = machine.outcome;
    state.failure_cause = machine.cause;
    transitions.push_back({state, from, from.empty() ? 0.0 : machine.now_s - from_entered_s});
  }

  void emit(double now_s) {
    robot::RobotCommand command;
    command.sequence_number = ++sequence;
    command.time_s = now_s;
    for (const auto& target : machine.targets)
      if (target) command.hands.push_back(*target);
    machine.command_changed = false;
    if (command.hands.empty()) return;
    pending = std::move(command);
    last_sent_s = now_s;
  }

  PickupConfig config;
  Machine machine;
  bool started = false;
  robot::TaskState state;
  std::vector<TaskTransition> transitions;
  std::optional<robot::RobotCommand> pending;
  std::optional<double> last_sent_s;
  std::uint64_t sequence = 0;
};

PickupController::PickupController(PickupConfig config)
    : impl_(std::make_unique<Impl>(std::move(config))) {}
PickupController::~PickupController() = default;

void PickupController::on_paper(const models::PaperState& paper, double now_s) {
  Machine& mc = impl_->machine;
  mc.paper = paper;
  if (paper.initialised && !paper.stale && paper.world_T_sheet.matrix().allFinite()) {
    mc.sheet_history.emplace_back(paper.data_time_s, paper.world_T_sheet);
    // Keep just over one window of history: the oldest entry shows whether it spans the window.
    while (mc.sheet_history.size() > 2 &&
           mc.sheet_history[1].first <= paper.data_time_s - impl_->config.still_window_s)
      mc.sheet_history.pop_front();
  } else {
    mc.sheet_history.clear();  // the track broke: stillness starts again
  }
  impl_->dispatch(EvPaper(), "paper", now_s);
}

void PickupController::on_robot(const robot::RobotState& state, double now_s) {
  for (HandSide side : {HandSide::kLeft, HandSide::kRight}) {
    const auto it = std::find_if(state.hands.begin(), state.hands.end(),
                                 [side](const HandState& h) { return h.hand == side; });
    if (it == state.hands.end())
      throw std::invalid_argument(std::string("PickupController: RobotState without the ") +
                                  (side == HandSide::kLeft ? "left" : "right") + " hand");
    if (!it->world_T_wrist.matrix().allFinite() || !std::isfinite(it->finger_opening_m))
      throw std::invalid_argument("PickupController: RobotState with a non-finite hand pose");
  }
  impl_->machine.robot_state = state;
  impl_->machine.robot_arrival_s = now_s;
  impl_->dispatch(EvRobot(), "robot", now_s);
}

void PickupController::on_tick(double now_s) {
  impl_->dispatch(EvTick(), "tick", now_s);
}

std::optional<robot::RobotCommand> PickupController::take_command() {
  return std::exchange(impl_->pending, std::nullopt);
}

std::vector<TaskTransition> PickupController::take_transitions() {
  return std::exchange(impl_->transitions, {});
}

const robot::TaskState& PickupController::state() const {
  return impl_->state;
}
const std::optional<BulgeEstimate>& PickupController::bulge() const {
  return impl_->machine.bulge;
}
const PickupConfig& PickupController::config() const {
  return impl_->config;
}

}  // namespace papertrack::task
