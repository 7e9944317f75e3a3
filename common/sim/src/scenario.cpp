#include "papertrack/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>

#include "papertrack/sim/sheet_shapes.hpp"
#include "world_random.hpp"

namespace papertrack::sim {
namespace {

double radians(double deg) {
  return deg * std::numbers::pi / 180.0;
}
// 0 -> 0, 1 -> 1 with zero slope at both ends: motions start and stop gently.
double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

constexpr double kDefaultSpacingMm = 4.0;
constexpr double kCreaseSpacingMm = 1.5;
constexpr double kCreaseRadiusMm = 5.0;

// Paper edges, and the paper direction that leaves the sheet across each.
enum Edge { kTop = 0, kRight = 1, kBottom = 2, kLeft = 3 };
double outward_angle(Edge e) {
  switch (e) {
    case kTop:
      return -std::numbers::pi / 2;
    case kRight:
      return 0.0;
    case kBottom:
      return std::numbers::pi / 2;
    case kLeft:
      return std::numbers::pi;
  }
  return 0.0;
}

// A hand resting on the sheet `inset_mm` inside an edge at fraction `along` (0..1) of it, its arm
// leaving across that edge.
HandOnSheet edge_hand(double w, double h, Edge e, double inset_mm, double along, double grey,
                      bool left_hand) {
  HandOnSheet hand;
  switch (e) {
    case kTop:
      hand.x_mm = along * w, hand.y_mm = inset_mm;
      break;
    case kRight:
      hand.x_mm = w - inset_mm, hand.y_mm = along * h;
      break;
    case kBottom:
      hand.x_mm = along * w, hand.y_mm = h - inset_mm;
      break;
    case kLeft:
      hand.x_mm = inset_mm, hand.y_mm = along * h;
      break;
  }
  hand.arm_angle_rad = outward_angle(e);
  hand.grey = grey;
  hand.left_hand = left_hand;
  return hand;
}

// The edge a paper direction leaves the sheet through, for axis-aligned directions.
Edge edge_towards(double dx, double dy) {
  if (std::abs(dx) >= std::abs(dy)) return dx > 0 ? kRight : kLeft;
  return dy > 0 ? kBottom : kTop;
}

// A scenario as two functions of (clamped) time: the sheet, and the anchors of its own hands.
class FunctionScenario final : public Scenario {
 public:
  using SheetAt = std::function<SheetMesh(double)>;
  using HandsAt = std::function<std::vector<HandOnSheet>(double)>;

  FunctionScenario(std::string name, double duration_s, SheetAt sheet_at, HandsAt hands_at)
      : name_(std::move(name)),
        duration_s_(duration_s),
        sheet_at_(std::move(sheet_at)),
        hands_at_(std::move(hands_at)) {}

  std::string name() const override { return name_; }
  double duration_s() const override { return duration_s_; }
  WorldState at(double t_s) const override {
    if (!std::isfinite(t_s)) throw std::invalid_argument("Scenario::at: time is not finite");
    const double t = std::clamp(t_s, 0.0, duration_s_);
    WorldState state;
    state.time_s = t_s;
    state.sheet = sheet_at_(t);
    if (hands_at_) {
      for (const HandOnSheet& h : hands_at_(t))
        state.hands.push_back(hand_on_sheet(h, state.sheet));
    }
    return state;
  }

 private:
  std::string name_;
  double duration_s_;
  SheetAt sheet_at_;
  HandsAt hands_at_;
};

class HandsAdded final : public Scenario {
 public:
  HandsAdded(std::unique_ptr<Scenario> inner, std::vector<HandOnSheet> hands)
      : inner_(std::move(inner)), hands_(std::move(hands)) {}
  std::string name() const override { return inner_->name(); }
  double duration_s() const override { return inner_->duration_s(); }
  WorldState at(double t_s) const override {
    WorldState state = inner_->at(t_s);
    for (const HandOnSheet& h : hands_)
      state.hands.push_back(hand_on_sheet(h, state.sheet));
    return state;
  }

 private:
  std::unique_ptr<Scenario> inner_;
  std::vector<HandOnSheet> hands_;
};

// Everything a scenario builder needs.
struct Setup {
  std::string name;
  double w = 210, h = 297;  // mm
  int cols = 2, rows = 2;
  ScenarioOptions options;
  detail::WorldRandom rng;
};

using Builder = std::unique_ptr<Scenario> (*)(Setup&);

std::unique_ptr<Scenario> make(Setup& s, double duration, FunctionScenario::SheetAt sheet_at,
                               std::vector<HandOnSheet> hands) {
  FunctionScenario::HandsAt hands_at;
  if (s.options.with_hands) {
    hands_at = [hands = std::move(hands)](double) { return hands; };
  }
  return std::make_unique<FunctionScenario>(s.name, duration, std::move(sheet_at),
                                            std::move(hands_at));
}

double hand_grey(detail::WorldRandom& rng) {
  return rng.uniform(120.0, 175.0);
}

// One hand near a random edge of a flat sheet.
std::vector<HandOnSheet> one_edge_hand(Setup& s) {
  const Edge e = static_cast<Edge>(s.rng.index(4));
  return {edge_hand(s.w, s.h, e, s.rng.uniform(35.0, 55.0), s.rng.uniform(0.3, 0.7),
                    hand_grey(s.rng), s.rng.coin())};
}

std::unique_ptr<Scenario> flat_on_table(Setup& s, markers::Face face) {
  const detail::TablePose pose = detail::random_table_pose(s.rng, s.w, s.h, s.options.workspace);
  const SheetPlacement placement =
      table_placement(s.w, s.h, pose.x_m, pose.y_m, pose.yaw_rad, face);
  const SheetMesh mesh = flat_mesh(s.w, s.h, s.cols, s.rows, placement);
  return make(
      s, 0.0, [mesh](double) { return mesh; }, one_edge_hand(s));
}

std::unique_ptr<Scenario> build_flat(Setup& s) {
  return flat_on_table(s, markers::Face::kFront);
}
std::unique_ptr<Scenario> build_flipped(Setup& s) {
  return flat_on_table(s, markers::Face::kBack);
}

// The across direction of a bend along paper y (the long side) or paper x.
double axis_angle(bool along_y) {
  return along_y ? std::numbers::pi / 2 : 0.0;
}

std::unique_ptr<Scenario> build_cylinder(Setup& s) {
  const detail::TablePose pose = detail::random_table_pose(s.rng, s.w, s.h, s.options.workspace);
  const bool along_y = s.rng.coin();
  const double radius_mm = s.rng.uniform(150.0, 300.0);
  const bool valley = s.rng.coin();  // front face concave (edges up) or convex (an arch)
  const double reach = s.w + s.h;
  GeneratorBend bend;
  bend.origin_mm = {0.5 * s.w, 0.5 * s.h};
  bend.across_angle_rad = axis_angle(along_y);
  bend.profile = BendProfile({{-reach, reach, (valley ? 1.0 : -1.0) / radius_mm}});
  SheetMesh mesh = bent_mesh(
      s.w, s.h, s.cols, s.rows,
      table_placement(s.w, s.h, pose.x_m, pose.y_m, pose.yaw_rad, markers::Face::kFront), bend);
  rest_on_table(mesh);
  const Edge e0 = along_y ? kTop : kLeft, e1 = along_y ? kBottom : kRight;
  const double g = hand_grey(s.rng);
  std::vector<HandOnSheet> hands = {edge_hand(s.w, s.h, e0, 40, 0.5, g, true),
                                    edge_hand(s.w, s.h, e1, 40, 0.5, g, false)};
  return make(
      s, 0.0, [mesh](double) { return mesh; }, hands);
}

std::unique_ptr<Scenario> build_corner_curl(Setup& s) {
  const detail::TablePose pose = detail::random_table_pose(s.rng, s.w, s.h, s.options.workspace);
  const int corner = s.rng.index(4);
  const Eigen::Vector2d corners[4] = {{0, 0}, {s.w, 0}, {s.w, s.h}, {0, s.h}};
  const Eigen::Vector2d c = corners[corner];
  const Eigen::Vector2d inward = (Eigen::Vector2d(0.5 * s.w, 0.5 * s.h) - c).normalized();
  const double angle = std::atan2(-inward.y(), -inward.x()) + radians(s.rng.uniform(-10.0, 10.0));
  const double cut_mm = s.rng.uniform(60.0, 100.0);  // corner's distance from the cut line
  const double radius_mm = s.rng.uniform(25.0, 40.0);
  GeneratorBend bend;
  bend.across_angle_rad = angle;
  const Eigen::Vector2d a(std::cos(angle), std::sin(angle));
  bend.origin_mm = c - cut_mm * a;
  bend.profile = BendProfile({{0.0, cut_mm + 1.0, 1.0 / radius_mm}});
  const SheetMesh mesh = bent_mesh(
      s.w, s.h, s.cols, s.rows,
      table_placement(s.w, s.h, pose.x_m, pose.y_m, pose.yaw_rad, markers::Face::kFront), bend);
  // A hand on the flat part, 75 mm from the opposite corner towards the centre (the direction
  // -inward), its arm leaving over that corner.
  const Eigen::Vector2d far = corners[(corner + 2) % 4];
  const Eigen::Vector2d palm = far - 75.0 * inward;
  HandOnSheet hand;
  hand.x_mm = palm.x();
  hand.y_mm = palm.y();
  hand.arm_angle_rad = std::atan2(far.y() - palm.y(), far.x() - palm.x());
  hand.grey = hand_grey(s.rng);
  return make(s, 0.0, [mesh](double) { return mesh; }, {hand});
}

std::unique_ptr<Scenario> build_s_bend(Setup& s) {
  const detail::TablePose pose = detail::random_table_pose(s.rng, s.w, s.h, s.options.workspace);
  const bool along_y = s.rng.coin();
  const bool from_far_edge = s.rng.coin();
  const double turn = s.rng.uniform(0.5, 0.9);  // heading at the inflection, rad
  const double length = along_y ? s.h : s.w;
  const double kappa = turn / (0.5 * length);
  GeneratorBend bend;
  // The profile starts on one edge and runs across the sheet.
  if (along_y) {
    bend.origin_mm = {0.0, from_far_edge ? s.h : 0.0};
    bend.across_angle_rad = from_far_edge ? -std::numbers::pi / 2 : std::numbers::pi / 2;
  } else {
    bend.origin_mm = {from_far_edge ? s.w : 0.0, 0.0};
    bend.across_angle_rad = from_far_edge ? std::numbers::pi : 0.0;
  }
  bend.profile = BendProfile({{0.0, 0.5 * length, kappa}, {0.5 * length, length + 1.0, -kappa}});
  SheetMesh mesh = bent_mesh(
      s.w, s.h, s.cols, s.rows,
      table_placement(s.w, s.h, pose.x_m, pose.y_m, pose.yaw_rad, markers::Face::kFront), bend);
  rest_on_table(mesh);
  // The raised end is held.
  const Edge raised =
      edge_towards(std::cos(bend.across_angle_rad), std::sin(bend.across_angle_rad));
  return make(s, 0.0, [mesh](double) { return mesh; },
              {edge_hand(s.w, s.h, raised, 40, 0.5, hand_grey(s.rng), false)});
}

std::unique_ptr<Scenario> build_crease(Setup& s) {
  const detail::TablePose pose = detail::random_table_pose(s.rng, s.w, s.h, s.options.workspace);
  const bool towards_bottom = s.rng.coin();
  const double angle = (towards_bottom ? std::numbers::pi / 2 : -std::numbers::pi / 2) +
                       radians(s.rng.uniform(-20.0, 20.0));
  const double offset_mm = s.rng.uniform(10.0, 50.0);  // fold line beyond the centre line
  const double fold = radians(s.rng.uniform(40.0, 100.0));
  GeneratorBend bend;
  bend.across_angle_rad = angle;
  const Eigen::Vector2d a(std::cos(angle), std::sin(angle));
  bend.origin_mm = Eigen::Vector2d(0.5 * s.w, 0.5 * s.h) + offset_mm * a;
  bend.profile = BendProfile({{0.0, kCreaseRadiusMm * fold, 1.0 / kCreaseRadiusMm}});
  const SheetMesh mesh = bent_mesh(
      s.w, s.h, s.cols, s.rows,
      table_placement(s.w, s.h, pose.x_m, pose.y_m, pose.yaw_rad, markers::Face::kFront), bend);
  return make(
      s, 0.0, [mesh](double) { return mesh; },
      {edge_hand(s.w, s.h, towards_bottom ? kBottom : kTop, 40, 0.5, hand_grey(s.rng), false)});
}

// A sheet lifted by one short edge (paper y = 0 or y = H): flat on the table from the other edge,
// then an arc of `radius_mm` turning up by `rise`, then straight up to the grip.
GeneratorBend lifted_bend(double w, double h, bool grip_at_top, double flat_mm, double radius_mm,
                          double rise_rad) {
  GeneratorBend bend;
  bend.origin_mm = {0.0, grip_at_top ? h : 0.0};
  bend.across_angle_rad = grip_at_top ? -std::numbers::pi / 2 : std::numbers::pi / 2;
  (void)w;
  if (rise_rad > 0) {
    bend.profile = BendProfile({{flat_mm, flat_mm + radius_mm * rise_rad, 1.0 / radius_mm}});
  }
  return bend;
}

std::unique_ptr<Scenario> build_hanging(Setup& s) {
  const detail::TablePose pose = detail::random_table_pose(s.rng, s.w, s.h, s.options.workspace);
  const bool grip_at_top = s.rng.coin();
  const double radius_mm = s.rng.uniform(30.0, 50.0);
  const double rise = radians(s.rng.uniform(55.0, 75.0));
  double grip_mm = s.rng.uniform(100.0, 180.0);  // height of the held edge
  // Straight part up to the grip, and what is left lying flat.
  const double arc_height = radius_mm * (1 - std::cos(rise));
  double straight = (grip_mm - arc_height) / std::sin(rise);
  double flat = s.h - radius_mm * rise - straight;
  if (flat < 0) {  // a very high grip for a short sheet: hang what there is
    straight += flat;
    flat = 0;
  }
  const GeneratorBend bend = lifted_bend(s.w, s.h, grip_at_top, flat, radius_mm, rise);
  const SheetMesh mesh = bent_mesh(
      s.w, s.h, s.cols, s.rows,
      table_placement(s.w, s.h, pose.x_m, pose.y_m, pose.yaw_rad, markers::Face::kFront), bend);
  return make(
      s, 0.0, [mesh](double) { return mesh; },
      {edge_hand(s.w, s.h, grip_at_top ? kTop : kBottom, 35, 0.5, hand_grey(s.rng), false)});
}

std::unique_ptr<Scenario> build_bend_grow(Setup& s) {
  const detail::TablePose pose = detail::random_table_pose(s.rng, s.w, s.h, s.options.workspace);
  const bool along_y = s.rng.coin();
  const double final_radius_mm = s.rng.uniform(120.0, 200.0);
  const double duration = 4.0;
  const SheetPlacement placement =
      table_placement(s.w, s.h, pose.x_m, pose.y_m, pose.yaw_rad, markers::Face::kFront);
  const double w = s.w, h = s.h;
  const int cols = s.cols, rows = s.rows;
  auto sheet_at = [=](double t) {
    GeneratorBend bend;
    bend.origin_mm = {0.5 * w, 0.5 * h};
    bend.across_angle_rad = axis_angle(along_y);
    bend.profile = BendProfile({{-(w + h), w + h, smoothstep(t / duration) / final_radius_mm}});
    return bent_mesh(w, h, cols, rows, placement, bend);  // the middle stays on the table
  };
  const Edge e0 = along_y ? kTop : kLeft, e1 = along_y ? kBottom : kRight;
  const double g = hand_grey(s.rng);
  return make(
      s, duration, sheet_at,
      {edge_hand(s.w, s.h, e0, 40, 0.5, g, true), edge_hand(s.w, s.h, e1, 40, 0.5, g, false)});
}

std::unique_ptr<Scenario> build_pickup(Setup& s) {
  const detail::TablePose pose = detail::random_table_pose(s.rng, s.w, s.h, s.options.workspace);
  const bool grip_at_top = s.rng.coin();
  const double radius_mm = s.rng.uniform(35.0, 50.0);
  const double final_rise = radians(s.rng.uniform(70.0, 80.0));
  const double lift_m = s.rng.uniform(0.08, 0.15);
  const double peel_s = 4.0, duration = 6.0;
  const SheetPlacement placement =
      table_placement(s.w, s.h, pose.x_m, pose.y_m, pose.yaw_rad, markers::Face::kFront);
  const double w = s.w, h = s.h;
  const int cols = s.cols, rows = s.rows;
  // Peeling: rise and straight length grow together, so that the flat part shrinks to nothing
  // (flat = h (1 - tau)); then the whole sheet is lifted off the table.
  auto sheet_at = [=](double t) {
    const double tau = smoothstep(t / peel_s);
    const double rise = final_rise * tau;
    const double flat = h * (1 - tau);
    SheetMesh mesh = bent_mesh(w, h, cols, rows, placement,
                               lifted_bend(w, h, grip_at_top, flat, radius_mm, rise));
    const double up = lift_m * smoothstep((t - peel_s) / (duration - peel_s));
    for (Eigen::Vector3d& p : mesh.nodes_m)
      p.z() += up;
    return mesh;
  };
  return make(
      s, duration, sheet_at,
      {edge_hand(s.w, s.h, grip_at_top ? kTop : kBottom, 35, 0.5, hand_grey(s.rng), false)});
}

std::unique_ptr<Scenario> build_slide(Setup& s) {
  // Centres that keep the sheet inside the workspace at every yaw, so every pose in between fits.
  const geometry::Workspace& ws = s.options.workspace;
  const double r = 0.5e-3 * std::hypot(s.w, s.h);
  const double x_lo = ws.x_min_m + r, x_hi = std::max(x_lo, ws.x_max_m - r);
  const double y_lo = ws.y_min_m + r, y_hi = std::max(y_lo, ws.y_max_m - r);
  const Eigen::Vector2d start(s.rng.uniform(x_lo, x_hi), s.rng.uniform(y_lo, y_hi));
  Eigen::Vector2d end = start;
  for (int attempt = 0; attempt < 32; ++attempt) {  // the longest of a few random slides
    const Eigen::Vector2d candidate(s.rng.uniform(x_lo, x_hi), s.rng.uniform(y_lo, y_hi));
    if ((candidate - start).norm() > (end - start).norm()) end = candidate;
  }
  const double yaw0 = s.rng.uniform(0.0, 2 * std::numbers::pi);
  const double yaw1 = yaw0 + radians(s.rng.uniform(-40.0, 40.0));
  const double duration = 4.0;
  const double w = s.w, h = s.h;
  const int cols = s.cols, rows = s.rows;
  auto sheet_at = [=](double t) {
    const double k = smoothstep(t / duration);
    const Eigen::Vector2d c = start + k * (end - start);
    return flat_mesh(
        w, h, cols, rows,
        table_placement(w, h, c.x(), c.y(), yaw0 + k * (yaw1 - yaw0), markers::Face::kFront));
  };
  // The pushing hand rests on the sheet, its arm trailing behind the motion.
  const SheetPlacement p0 =
      table_placement(w, h, start.x(), start.y(), yaw0, markers::Face::kFront);
  const Eigen::Vector3d motion(end.x() - start.x(), end.y() - start.y(), 0.0);
  HandOnSheet hand;
  hand.x_mm = s.rng.uniform(0.35, 0.65) * w;
  hand.y_mm = s.rng.uniform(0.35, 0.65) * h;
  hand.arm_angle_rad = std::atan2(-motion.dot(p0.y_axis), -motion.dot(p0.x_axis));
  hand.grey = hand_grey(s.rng);
  return make(s, duration, sheet_at, {hand});
}

struct Entry {
  const char* name;
  Builder build;
  double spacing_mm;
  const char* description;
};

constexpr Entry kScenarios[] = {
    {"flat", build_flat, kDefaultSpacingMm, "flat, front up, at a random pose in the workspace"},
    {"flipped", build_flipped, kDefaultSpacingMm, "flat, back face up, at a random pose"},
    {"cylinder", build_cylinder, kDefaultSpacingMm,
     "bent as a cylinder (radius 150-300 mm) along one side, valley or arch, resting on the table"},
    {"corner_curl", build_corner_curl, kDefaultSpacingMm,
     "one corner curled up about a diagonal line (radius 25-40 mm, up to a roll over the sheet)"},
    {"s_bend", build_s_bend, kDefaultSpacingMm,
     "an S: two opposite arcs across the sheet, one end on the table, the other raised 5-12 cm"},
    {"crease", build_crease, kCreaseSpacingMm,
     "a sharp fold (radius 5 mm, 40-100 degrees) near the middle, one part flat, one raised"},
    {"hanging", build_hanging, kDefaultSpacingMm,
     "lifted by a short edge to 10-18 cm, hanging down to the table and lying on it"},
    {"bend_grow", build_bend_grow, kDefaultSpacingMm,
     "4 s: flat to a cylindrical valley of radius 120-200 mm, edges rising"},
    {"pickup", build_pickup, kDefaultSpacingMm,
     "6 s: a short edge is peeled up until the sheet hangs from it, then lifted off the table"},
    {"slide", build_slide, kDefaultSpacingMm, "4 s: flat, slid and turned across the table"},
};

const Entry& find_entry(std::string_view name) {
  for (const Entry& e : kScenarios) {
    if (name == e.name) return e;
  }
  std::string known;
  for (const Entry& e : kScenarios)
    known += std::string(known.empty() ? "" : ", ") + e.name;
  throw std::invalid_argument("unknown scenario \"" + std::string(name) + "\" (known: " + known +
                              ")");
}

}  // namespace

std::vector<std::string> scenario_names() {
  std::vector<std::string> names;
  for (const Entry& e : kScenarios)
    names.emplace_back(e.name);
  return names;
}

std::string scenario_description(std::string_view name) {
  return find_entry(name).description;
}

std::unique_ptr<Scenario> make_scenario(std::string_view name, std::uint32_t seed,
                                        const ScenarioOptions& options) {
  const Entry& entry = find_entry(name);
  if (!(options.paper_width_mm > 0) || !(options.paper_height_mm > 0) ||
      !std::isfinite(options.paper_width_mm * options.paper_height_mm)) {
    throw std::invalid_argument("scenario: paper size must be positive");
  }
  if (!(options.node_spacing_mm >= 0) || !std::isfinite(options.node_spacing_mm)) {
    throw std::invalid_argument("scenario: node spacing must be >= 0 (0: default)");
  }
  const geometry::Workspace& ws = options.workspace;
  if (!(ws.x_max_m > ws.x_min_m) || !(ws.y_max_m > ws.y_min_m) ||
      !std::isfinite(ws.size_x_m() * ws.size_y_m())) {
    throw std::invalid_argument("scenario: the workspace is empty");
  }
  const double spacing = options.node_spacing_mm > 0 ? options.node_spacing_mm : entry.spacing_mm;
  Setup setup{entry.name,
              options.paper_width_mm,
              options.paper_height_mm,
              node_count_for_spacing(options.paper_width_mm, spacing),
              node_count_for_spacing(options.paper_height_mm, spacing),
              options,
              detail::WorldRandom(seed, entry.name)};
  return entry.build(setup);
}

std::unique_ptr<Scenario> with_hands_on_sheet(std::unique_ptr<Scenario> scenario,
                                              std::vector<HandOnSheet> hands) {
  if (!scenario) throw std::invalid_argument("with_hands_on_sheet: no scenario");
  return std::make_unique<HandsAdded>(std::move(scenario), std::move(hands));
}

}  // namespace papertrack::sim
