#include "papertrack/robot_sim/robot_world.hpp"

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/ConstraintSolver/btSequentialImpulseConstraintSolver.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletSoftBody/btSoftBody.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <LinearMath/btDefaultMotionState.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "papertrack/robot/command_deadline.hpp"

namespace papertrack::robot_sim {
namespace {

// Bullet works in centimetres (as the tracker's model, docs/models.md): node spacing and
// fingertip radii are then of the order of one unit, far from Bullet's absolute epsilons.
constexpr double kUnitsPerMetre = 100.0;
constexpr double kTableHalfThicknessM = 0.1;
// Sparse SDF voxel: a quarter of a fingertip radius, so that the spheres' distance field is
// sampled finely enough for contact with the nodes (the default 0.25 units misses light touches).
constexpr double kSdfVoxelM = 0.0025;

btScalar units(double metres) {
  return static_cast<btScalar>(metres * kUnitsPerMetre);
}
btVector3 to_bullet(const Eigen::Vector3d& world_m) {
  return btVector3(units(world_m.x()), units(world_m.y()), units(world_m.z()));
}
Eigen::Vector3d from_bullet(const btVector3& v) {
  return Eigen::Vector3d(v.x(), v.y(), v.z()) / kUnitsPerMetre;
}

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("robot world: " + what);
}

bool finite(const Eigen::Isometry3d& pose) {
  return pose.matrix().allFinite();
}

/// One rubber fingertip: a kinematic sphere moved through its motion state.
struct Fingertip {
  double radius_m = 0.01;
  double friction = 1.0;
  std::unique_ptr<btSphereShape> shape;
  std::unique_ptr<btDefaultMotionState> motion_state;
  std::unique_ptr<btRigidBody> body;
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  // where it is (after the table clamp)
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  double press_m = 0.0;         // depth of its command below the sheet on the table
  double normal_force_n = 0.0;  // the pressing (or squeezing) force
  std::vector<int> contact_nodes;
  bool touches_table = false;
};

struct Hand {
  Hand(robot::HandSide s, const robot::HandGeometry& g, const Eigen::Isometry3d& start,
       double opening_m, double deadline_s)
      : side(s), geometry(g), motion(start, opening_m), deadline(deadline_s) {}
  robot::HandSide side;
  robot::HandGeometry geometry;
  HandMotion motion;
  robot::CommandDeadline deadline;
  double stiffness = 1.0;
  std::uint32_t faults = robot::kNoFault;
  bool timed_out = false;
  std::vector<Fingertip> tips;
  bool holding = false;
  double pinch_opening_m = 0.0;
  std::vector<int> anchored;  // nodes anchored by the pinch
};

/// A node sticking to a fingertip by friction: where on the table plane, relative to the
/// fingertip's centre, it sticks.
struct Stick {
  int hand = -1;  // -1: not sticking
  int tip = -1;
  Eigen::Vector2d offset_m = Eigen::Vector2d::Zero();
};

}  // namespace

struct RobotWorld::Impl {
  RobotWorldOptions options;
  int cols = 0;
  int rows = 0;
  double time_s = 0.0;
  double carry_s = 0.0;
  std::uint64_t last_sequence = 0;
  double node_mass_kg = 0.0;
  // The height of a fingertip centre resting on the sheet lying on the table.
  double rest_node_z_m = sim::kSheetRestHeight_m;

  // Bullet, owned here; the world holds raw pointers to bodies, removed before destruction.
  std::unique_ptr<btSoftBodyRigidBodyCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btSoftRigidDynamicsWorld> world;
  std::unique_ptr<btBoxShape> table_shape;
  std::unique_ptr<btRigidBody> table;
  std::unique_ptr<btSoftBody> sheet;

  std::vector<Hand> hands;  // [0] left, [1] right (HandSide's values)
  std::vector<Stick> sticks;
  std::vector<double> compression;  // per node, working memory of measure_links

  Impl(const RobotWorldOptions& o, const SheetStart& start) : options(o) {
    const SheetPhysics& s = options.sheet;
    cols = sim::node_count_for_spacing(s.width_mm, s.node_spacing_mm);
    rows = sim::node_count_for_spacing(s.height_mm, s.node_spacing_mm);
    build_world();
    build_sheet(start);
    add_hand(robot::HandSide::kLeft, options.left_hand, options.left_start);
    add_hand(robot::HandSide::kRight, options.right_hand, options.right_start);
    sticks.assign(static_cast<std::size_t>(sheet->m_nodes.size()), Stick{});
    compression.assign(sticks.size(), 0.0);
  }

  ~Impl() {
    for (Hand& h : hands)
      for (Fingertip& t : h.tips)
        if (t.body) world->removeRigidBody(t.body.get());
    if (sheet) world->removeSoftBody(sheet.get());
    if (table) world->removeRigidBody(table.get());
  }

  void build_world() {
    collision_config = std::make_unique<btSoftBodyRigidBodyCollisionConfiguration>();
    dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btSequentialImpulseConstraintSolver>();
    world = std::make_unique<btSoftRigidDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                       solver.get(), collision_config.get());
    const btScalar g = units(-options.gravity_m_s2);
    world->setGravity(btVector3(0, 0, g));
    btSoftBodyWorldInfo& info = world->getWorldInfo();
    info.m_gravity = btVector3(0, 0, g);  // world.setGravity does not reach soft bodies
    info.air_density = 0;
    info.m_sparsesdf.setDefaultVoxelsz(units(kSdfVoxelM));
    info.m_sparsesdf.Reset();

    // A box, not a plane: the soft body's rigid contacts need a convex shape's distance field.
    // Its top lies one margin below the sheet's rest height, so nodes rest at kSheetRestHeight_m.
    const double half_z = kTableHalfThicknessM;
    table_shape = std::make_unique<btBoxShape>(btVector3(
        units(options.table_half_size_m), units(options.table_half_size_m), units(half_z)));
    table_shape->setMargin(0);
    btTransform pose;
    pose.setIdentity();
    pose.setOrigin(btVector3(0, 0, units(rest_node_z_m - options.sheet.margin_m - half_z)));
    btRigidBody::btRigidBodyConstructionInfo info_table(0, nullptr, table_shape.get());
    info_table.m_startWorldTransform = pose;
    info_table.m_friction = static_cast<btScalar>(options.sheet.table_friction);
    table = std::make_unique<btRigidBody>(info_table);
    world->addRigidBody(table.get());
  }

  int id(int c, int r) const { return r * cols + c; }

  void build_sheet(const SheetStart& start) {
    const SheetPhysics& s = options.sheet;
    btSoftBodyWorldInfo& info = world->getWorldInfo();
    // Rest shape: the flat paper (rest lengths are taken from it before the start shape is set).
    const sim::SheetMesh flat =
        sim::flat_mesh(s.width_mm, s.height_mm, cols, rows, start.placement);
    const int n = cols * rows;
    node_mass_kg = s.mass_kg / n;
    std::vector<btVector3> x(static_cast<std::size_t>(n));
    std::vector<btScalar> m(static_cast<std::size_t>(n), static_cast<btScalar>(node_mass_kg));
    for (int i = 0; i < n; ++i)
      x[static_cast<std::size_t>(i)] = to_bullet(flat.nodes_m[static_cast<std::size_t>(i)]);
    sheet = std::make_unique<btSoftBody>(&info, n, x.data(), m.data());

    btSoftBody::Material* stretch = sheet->m_materials[0];
    stretch->m_kLST = static_cast<btScalar>(s.stretch_stiffness);
    stretch->m_kAST = 0;
    stretch->m_kVST = 0;
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        if (c + 1 < cols) sheet->appendLink(id(c, r), id(c + 1, r), stretch);
        if (r + 1 < rows) sheet->appendLink(id(c, r), id(c, r + 1), stretch);
        if (c + 1 < cols && r + 1 < rows) {
          // Both diagonals: shear resisted symmetrically (the tracker's model has one).
          sheet->appendLink(id(c, r), id(c + 1, r + 1), stretch);
          sheet->appendLink(id(c + 1, r), id(c, r + 1), stretch);
          sheet->appendFace(id(c, r), id(c + 1, r), id(c + 1, r + 1), stretch);
          sheet->appendFace(id(c, r), id(c + 1, r + 1), id(c, r + 1), stretch);
        }
      }
    }
    if (s.bending_distance >= 2) {
      btSoftBody::Material* bending = sheet->appendMaterial();
      bending->m_kLST = static_cast<btScalar>(s.bending_stiffness);
      bending->m_kAST = 0;
      bending->m_kVST = 0;
      for (int k = 2; k <= s.bending_distance; ++k) {
        for (int r = 0; r < rows; ++r) {
          for (int c = 0; c < cols; ++c) {
            if (c + k < cols) sheet->appendLink(id(c, r), id(c + k, r), bending);
            if (r + k < rows) sheet->appendLink(id(c, r), id(c, r + k), bending);
          }
        }
      }
    }
    btSoftBody::Config& cfg = sheet->m_cfg;
    cfg.piterations = s.position_iterations;
    cfg.kDP = static_cast<btScalar>(s.damping);
    cfg.kDF = 1;   // friction = body friction (table, fingertips)
    cfg.kKHR = 1;  // hard contacts with the kinematic fingertips (default 0.1 is far too soft)
    cfg.kCHR = 1;
    cfg.kSHR = 1;
    cfg.kAHR = 1;  // pinch anchors hold fully
    cfg.kMT = 0;
    cfg.aeromodel = btSoftBody::eAeroModel::V_Point;
    cfg.collisions = btSoftBody::fCollision::SDF_RS;
    sheet->getCollisionShape()->setMargin(units(s.margin_m));
    sheet->setActivationState(DISABLE_DEACTIVATION);
    sheet->updateConstants();
    sheet->m_bUpdateRtCst = false;

    // The start shape, at rest on the table.
    sim::SheetMesh shape = start.bend ? sim::bent_mesh(s.width_mm, s.height_mm, cols, rows,
                                                       start.placement, *start.bend)
                                      : flat;
    sim::rest_on_table(shape, rest_node_z_m);
    for (int i = 0; i < n; ++i) {
      btSoftBody::Node& node = sheet->m_nodes[i];
      node.m_x = node.m_q = to_bullet(shape.nodes_m[static_cast<std::size_t>(i)]);
      node.m_v = node.m_vn = node.m_f = btVector3(0, 0, 0);
    }
    sheet->updateBounds();
    world->addSoftBody(sheet.get());
  }

  void add_hand(robot::HandSide side, const robot::HandGeometry& geometry,
                const Eigen::Isometry3d& start) {
    Hand h(side, geometry, start, options.start_opening_m, options.command_deadline_s);
    for (std::size_t k = 0; k < geometry.fingertips.size(); ++k) {
      Fingertip t;
      t.radius_m = geometry.fingertip_radius_m;
      t.friction = geometry.fingertip_friction;
      t.shape = std::make_unique<btSphereShape>(units(t.radius_m));
      btTransform pose;
      pose.setIdentity();
      t.motion_state = std::make_unique<btDefaultMotionState>(pose);
      btRigidBody::btRigidBodyConstructionInfo info(0, t.motion_state.get(), t.shape.get());
      info.m_friction = static_cast<btScalar>(t.friction);
      t.body = std::make_unique<btRigidBody>(info);
      t.body->setCollisionFlags(t.body->getCollisionFlags() |
                                btCollisionObject::CF_KINEMATIC_OBJECT);
      t.body->setActivationState(DISABLE_DEACTIVATION);
      world->addRigidBody(t.body.get());
      h.tips.push_back(std::move(t));
    }
    hands.push_back(std::move(h));
    place_tips(hands.back(), 0.0);
  }

  /// Height of a fingertip's centre resting on the sheet that lies on the table.
  double tip_floor_z(const Fingertip& t) const {
    return rest_node_z_m + options.sheet.margin_m + t.radius_m;
  }

  /// Clamps the hand above the table, puts its fingertips where its motion says (each finger
  /// yielding upwards to the sheet on the table) and records how deep each was commanded.
  void place_tips(Hand& h, double dt) {
    std::vector<Eigen::Vector3d> tips =
        robot::fingertips_in_world_m(h.geometry, h.motion.world_T_wrist(), h.motion.opening_m());
    double lift = 0.0;
    for (std::size_t k = 0; k < tips.size(); ++k)
      lift =
          std::max(lift, tip_floor_z(h.tips[k]) - options.contact.max_press_depth_m - tips[k].z());
    if (lift > 0.0) {
      h.motion.shift(Eigen::Vector3d(0, 0, lift));
      for (Eigen::Vector3d& t : tips)
        t.z() += lift;
      h.faults |= robot::kCollision;
    } else {
      h.faults &= ~static_cast<std::uint32_t>(robot::kCollision);
    }
    for (std::size_t k = 0; k < tips.size(); ++k) {
      Fingertip& t = h.tips[k];
      const double floor_z = tip_floor_z(t);
      t.press_m = std::max(0.0, floor_z - tips[k].z());
      Eigen::Vector3d centre = tips[k];
      centre.z() = std::max(centre.z(), floor_z);
      t.velocity_m_s =
          dt > 0.0 ? Eigen::Vector3d((centre - t.centre_m) / dt) : Eigen::Vector3d::Zero();
      t.centre_m = centre;
      btTransform pose;
      pose.setIdentity();
      pose.setOrigin(to_bullet(centre));
      t.motion_state->setWorldTransform(pose);
      if (dt <= 0.0) t.body->setWorldTransform(pose);
    }
  }

  Eigen::Vector3d node_m(int i) const { return from_bullet(sheet->m_nodes[i].m_x); }

  void find_contacts() {
    const double margin = options.sheet.margin_m;
    const double tol = options.contact.contact_tolerance_m;
    for (Hand& h : hands) {
      for (Fingertip& t : h.tips) {
        t.contact_nodes.clear();
        const double reach = t.radius_m + margin + tol;
        for (int i = 0; i < sheet->m_nodes.size(); ++i)
          if ((node_m(i) - t.centre_m).squaredNorm() < reach * reach) t.contact_nodes.push_back(i);
        t.touches_table = t.press_m > 0.0;
      }
    }
  }

  void compute_forces() {
    const ContactModel& c = options.contact;
    for (Hand& h : hands) {
      const double cap = h.stiffness * c.max_press_force_n;
      // Each side of the hand (thumb, fingers) carries half of the hand's press stiffness,
      // shared by its fingertips: a thumb opposing two fingers presses as hard as both together,
      // so that neither side's grip on the sheet is the weaker one by construction.
      const auto on_side = [&](int side) {
        return static_cast<double>(
            std::count_if(h.geometry.fingertips.begin(), h.geometry.fingertips.end(),
                          [&](const robot::FingertipPlacement& f) { return f.side == side; }));
      };
      const double n_tips = static_cast<double>(h.tips.size());
      for (std::size_t k = 0; k < h.tips.size(); ++k) {
        Fingertip& t = h.tips[k];
        const double share = n_tips / (2.0 * on_side(h.geometry.fingertips[k].side));
        t.normal_force_n = std::min(cap, h.stiffness * share * c.press_stiffness_n_m * t.press_m);
      }
      if (!h.holding) continue;
      // A closed pinch squeezes the sheet: each side by half the overlap of the two spheres
      // and the sheet's contact thickness.
      for (std::size_t a = 0; a < h.tips.size(); ++a)
        for (std::size_t b = 0; b < h.tips.size(); ++b) {
          if (h.geometry.fingertips[a].side != -1 || h.geometry.fingertips[b].side != 1) continue;
          Fingertip& ta = h.tips[a];
          Fingertip& tb = h.tips[b];
          const double gap = ta.radius_m + tb.radius_m + 2.0 * options.sheet.margin_m -
                             (ta.centre_m - tb.centre_m).norm();
          const double squeeze =
              std::min(cap, h.stiffness * c.press_stiffness_n_m * std::max(0.0, 0.5 * gap));
          ta.normal_force_n = std::max(ta.normal_force_n, squeeze);
          tb.normal_force_n = std::max(tb.normal_force_n, squeeze);
        }
    }
  }

  /// Before a substep: sticking nodes move with their fingertip along the table plane.
  void drive_sticks() {
    for (std::size_t i = 0; i < sticks.size(); ++i) {
      const Stick& s = sticks[i];
      if (s.hand < 0) continue;
      const Fingertip& t =
          hands[static_cast<std::size_t>(s.hand)].tips[static_cast<std::size_t>(s.tip)];
      btSoftBody::Node& node = sheet->m_nodes[static_cast<int>(i)];
      node.m_v.setX(units(t.velocity_m_s.x()));
      node.m_v.setY(units(t.velocity_m_s.y()));
    }
  }

  bool anchored(int node) const { return sheet->m_nodes[node].m_battach != 0; }

  /// After a substep: the stick-slip friction of pressing fingertips.
  void update_friction(double dt) {
    // Release sticks whose fingertip stopped pressing or lost the node.
    for (std::size_t i = 0; i < sticks.size(); ++i) {
      Stick& s = sticks[i];
      if (s.hand < 0) continue;
      const Fingertip& t =
          hands[static_cast<std::size_t>(s.hand)].tips[static_cast<std::size_t>(s.tip)];
      const bool still = t.normal_force_n > 0.0 && !anchored(static_cast<int>(i)) &&
                         std::find(t.contact_nodes.begin(), t.contact_nodes.end(),
                                   static_cast<int>(i)) != t.contact_nodes.end();
      if (!still) s = Stick{};
    }
    for (std::size_t hi = 0; hi < hands.size(); ++hi) {
      const Hand& h = hands[hi];
      for (std::size_t ti = 0; ti < h.tips.size(); ++ti) {
        const Fingertip& t = h.tips[ti];
        if (t.normal_force_n <= 0.0 || t.contact_nodes.empty()) continue;
        const double limit_n =
            t.friction * t.normal_force_n / static_cast<double>(t.contact_nodes.size());
        const Eigen::Vector2d tip_xy = t.centre_m.head<2>();

        for (int node : t.contact_nodes) {
          if (anchored(node)) continue;
          Stick& s = sticks[static_cast<std::size_t>(node)];
          const Eigen::Vector2d x = node_m(node).head<2>();
          if (s.hand < 0) {
            s.hand = static_cast<int>(hi);
            s.tip = static_cast<int>(ti);
            s.offset_m = x - tip_xy;
            continue;
          }
          if (s.hand != static_cast<int>(hi) || s.tip != static_cast<int>(ti)) continue;
          const Eigen::Vector2d stick_point = tip_xy + s.offset_m;
          // The sheet's tangential pull on the node: the force that moved its mass this far in
          // one substep (F = m dx / dt^2), as position-based friction compares displacements.
          const Eigen::Vector2d pull = x - stick_point;
          const double demand_n = node_mass_kg * pull.norm() / (dt * dt);
          btSoftBody::Node& n = sheet->m_nodes[node];
          if (demand_n > limit_n) {
            // Slip: the sticking point is dragged along to the edge of the friction cone.
            s.offset_m += pull * (1.0 - limit_n / demand_n);
          } else {
            n.m_x.setX(units(stick_point.x()));
            n.m_x.setY(units(stick_point.y()));
          }
          // The pressed sheet conforms to the rubber: a sticking node lies on the fingertip's
          // lower surface (one margin off it). Off the centre that surface curves up, so the free
          // sheet beside the contact meets it uphill and in-plane compression lifts it (the start
          // of a buckle) instead of staying planar, where gravity would win.
          const Eigen::Vector2d at = Eigen::Vector2d(n.m_x.x(), n.m_x.y()) / kUnitsPerMetre;
          const double reach = t.radius_m + options.sheet.margin_m;
          const double d2 = (at - tip_xy).squaredNorm();
          if (d2 < reach * reach)
            n.m_x.setZ(std::max(n.m_x.z(), units(t.centre_m.z() - std::sqrt(reach * reach - d2))));
          n.m_v.setX(units(t.velocity_m_s.x()));
          n.m_v.setY(units(t.velocity_m_s.y()));
        }
      }
    }
  }

  void anchor_node(int node, Fingertip& t, std::vector<int>& list) {
    if (anchored(node)) return;
    sticks[static_cast<std::size_t>(node)] = Stick{};
    sheet->appendAnchor(node, t.body.get(), false, 1);
    list.push_back(node);
  }

  void release_anchors(Hand& h) {
    for (int node : h.anchored) {
      btSoftBody::Node* n = &sheet->m_nodes[node];
      for (int k = sheet->m_anchors.size() - 1; k >= 0; --k)
        if (sheet->m_anchors[k].m_node == n) sheet->m_anchors.removeAtIndex(k);
      n->m_battach = 0;
    }
    h.anchored.clear();
    h.holding = false;
  }

  /// The pinch rule: closes when two opposite fingertips both touch the sheet between them and
  /// are closer than 2 radii + sheet thickness + tolerance; opens when the fingers open.
  void update_pinches() {
    const double thickness = 2.0 * options.sheet.margin_m;
    for (Hand& h : hands) {
      if (h.holding) {
        if (h.motion.opening_m() > h.pinch_opening_m + options.contact.release_opening_m)
          release_anchors(h);
        continue;
      }
      for (std::size_t a = 0; a < h.tips.size() && !h.holding; ++a) {
        for (std::size_t b = 0; b < h.tips.size() && !h.holding; ++b) {
          if (h.geometry.fingertips[a].side != -1 || h.geometry.fingertips[b].side != 1) continue;
          Fingertip& ta = h.tips[a];
          Fingertip& tb = h.tips[b];
          if (ta.contact_nodes.empty() || tb.contact_nodes.empty()) continue;
          const Eigen::Vector3d ab = tb.centre_m - ta.centre_m;
          const double d = ab.norm();
          if (d < 1e-9 ||
              d > ta.radius_m + tb.radius_m + thickness + options.contact.pinch_tolerance_m)
            continue;
          const Eigen::Vector3d u = ab / d;
          // The sheet lies between: each fingertip's contacts lie towards the other one.
          const auto towards = [&](const Fingertip& t, const Eigen::Vector3d& dir) {
            Eigen::Vector3d mean = Eigen::Vector3d::Zero();
            for (int node : t.contact_nodes)
              mean += node_m(node);
            mean /= static_cast<double>(t.contact_nodes.size());
            const Eigen::Vector3d to = mean - t.centre_m;
            return to.norm() > 1e-9 && to.normalized().dot(dir) > 0.5;
          };
          if (!towards(ta, u) || !towards(tb, -u)) continue;
          for (int node : ta.contact_nodes)
            anchor_node(node, ta, h.anchored);
          for (int node : tb.contact_nodes)
            anchor_node(node, tb, h.anchored);
          h.holding = !h.anchored.empty();
          h.pinch_opening_m = h.motion.opening_m();
        }
      }
    }
  }

  /// Per node, from its structural links after a substep: the largest compressive strain (for
  /// the buckling seed).
  void measure_links() {
    std::fill(compression.begin(), compression.end(), 0.0);
    const btSoftBody::Material* stretch = sheet->m_materials[0];
    for (int k = 0; k < sheet->m_links.size(); ++k) {
      const btSoftBody::Link& l = sheet->m_links[k];
      if (l.m_material != stretch || l.m_rl <= 0) continue;
      const btVector3 d = l.m_n[1]->m_x - l.m_n[0]->m_x;
      const double len = d.length();
      const auto a = static_cast<std::size_t>(l.m_n[0] - &sheet->m_nodes[0]);
      const auto b = static_cast<std::size_t>(l.m_n[1] - &sheet->m_nodes[0]);
      const double strain = (l.m_rl - len) / l.m_rl;
      if (strain > 0) {
        compression[a] = std::max(compression[a], strain);
        compression[b] = std::max(compression[b], strain);
      }
    }
  }

  /// The buckling seed: Bullet's position-based links give a flat sheet pressed together in
  /// its plane no direction out of it (a compressed, perfectly flat chain stays flat, and gravity
  /// flattens any lift smaller than g dt^2 per substep), where real paper buckles under
  /// millinewtons at its slightest imperfection. So a free node resting on the table whose
  /// structural links are compressed gets a small upward velocity, in proportion to the
  /// compression: the sheet escapes upwards (the table forbids downwards) and the links then
  /// resolve the buckle themselves. A sheet without in-plane compression never gets any.
  void seed_buckling() {
    const ContactModel& c = options.contact;
    const double on_table_z = rest_node_z_m + options.sheet.margin_m;
    for (std::size_t i = 0; i < compression.size(); ++i) {
      if (compression[i] < c.buckle_strain || sticks[i].hand >= 0) continue;
      btSoftBody::Node& n = sheet->m_nodes[static_cast<int>(i)];
      // Only nodes lying on the table (not hanging over its edge).
      const double half = units(options.table_half_size_m);
      if (n.m_battach || n.m_x.z() > units(on_table_z) ||
          n.m_x.z() < units(rest_node_z_m - 2 * options.sheet.margin_m) ||
          std::abs(n.m_x.x()) > half || std::abs(n.m_x.y()) > half)
        continue;
      const double speed =
          c.buckle_seed_m_s * std::min(1.0, compression[i] / (4 * c.buckle_strain));
      n.m_v.setZ(std::max(n.m_v.z(), units(speed)));
    }
  }

  void substep(double dt) {
    for (Hand& h : hands) {
      if (h.deadline.expired(time_s) && !h.timed_out) {
        h.motion.stop();
        h.timed_out = true;
      }
      if (h.timed_out) h.faults |= robot::kCommandTimeout;
      h.motion.advance(dt, options.motion);
      place_tips(h, dt);
    }
    drive_sticks();
    world->stepSimulation(static_cast<btScalar>(dt), 0);  // one step of exactly dt
    time_s += dt;
    find_contacts();
    compute_forces();
    measure_links();
    update_friction(dt);
    update_pinches();
    seed_buckling();
  }
};

RobotWorld::RobotWorld(const RobotWorldOptions& o, const SheetStart& start) {
  const SheetPhysics& s = o.sheet;
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const auto unit = [](double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; };
  check(positive(s.width_mm) && positive(s.height_mm), "sheet size must be > 0");
  check(positive(s.node_spacing_mm) && s.node_spacing_mm <= 0.5 * std::min(s.width_mm, s.height_mm),
        "node_spacing_mm must be > 0 and at most half the sheet");
  check(positive(s.mass_kg), "sheet mass must be > 0");
  check(unit(s.stretch_stiffness) && unit(s.bending_stiffness) && unit(s.damping),
        "sheet stiffness and damping must be in [0, 1]");
  check(s.position_iterations >= 1, "position_iterations must be >= 1");
  check(positive(s.margin_m) && s.margin_m < 0.005, "sheet margin must be in (0, 5 mm)");
  check(std::isfinite(s.table_friction) && s.table_friction >= 0, "table friction must be >= 0");
  const ContactModel& c = o.contact;
  check(positive(c.contact_tolerance_m) && positive(c.press_stiffness_n_m) &&
            positive(c.max_press_force_n) && positive(c.max_press_depth_m) &&
            positive(c.pinch_tolerance_m) && positive(c.buckle_strain) &&
            positive(c.buckle_seed_m_s) && positive(c.release_opening_m),
        "contact parameters must be > 0");
  check(positive(o.motion.max_speed_m_s) && positive(o.motion.max_accel_m_s2) &&
            positive(o.motion.max_turn_rad_s) && positive(o.motion.max_finger_speed_m_s),
        "motion limits must be > 0");
  check(positive(o.substep_s) && o.substep_s <= 0.01, "substep_s must be in (0, 10 ms]");
  // Kinematic fingertips must move less than the collision margin per substep: the wrist's
  // speed, half the opening's rate and the turn rate times the farthest fingertip's lever.
  const auto lever = [](const robot::HandGeometry& g) {
    return std::hypot(g.finger_length_m, 0.5 * g.max_opening_m);
  };
  const double tip_speed =
      o.motion.max_speed_m_s + 0.5 * o.motion.max_finger_speed_m_s +
      o.motion.max_turn_rad_s * std::max(lever(o.left_hand), lever(o.right_hand));
  check(tip_speed * o.substep_s < s.margin_m,
        "the fastest fingertip motion per substep must stay below the collision margin");
  check(std::isfinite(o.gravity_m_s2) && o.gravity_m_s2 >= 0, "gravity must be >= 0");
  check(positive(o.command_deadline_s), "command deadline must be > 0");
  check(positive(o.table_half_size_m), "table size must be > 0");
  check(finite(o.left_start) && finite(o.right_start), "hand start poses must be finite");
  check(!o.left_hand.fingertips.empty() && !o.right_hand.fingertips.empty(),
        "each hand needs fingertips");
  check(start.placement.origin_m.allFinite(), "sheet placement must be finite");
  impl_ = std::make_unique<Impl>(o, start);
}

RobotWorld::~RobotWorld() = default;

void RobotWorld::apply(const robot::RobotCommand& command, double now_s) {
  check(std::isfinite(now_s), "command time must be finite");
  std::array<bool, 2> named{false, false};
  for (const robot::HandCommand& hc : command.hands) {
    const auto index = static_cast<std::size_t>(hc.hand);
    check(index < 2, "unknown hand");
    check(!named[index], "a hand is named twice in one command");
    named[index] = true;
    check(finite(hc.world_T_wrist_target), "wrist target must be finite");
    check(std::isfinite(hc.finger_opening_m) && hc.finger_opening_m >= 0,
          "finger opening must be >= 0");
    check(std::isfinite(hc.stiffness) && hc.stiffness >= 0 && hc.stiffness <= 1,
          "stiffness must be in [0, 1]");
    check(std::isfinite(hc.max_speed_m_s) && hc.max_speed_m_s >= 0, "max speed must be >= 0");
  }
  Impl& m = *impl_;
  for (const robot::HandCommand& hc : command.hands) {
    Hand& h = m.hands[static_cast<std::size_t>(hc.hand)];
    Eigen::Isometry3d target = hc.world_T_wrist_target;
    const Eigen::Vector3d p = target.translation();
    const Eigen::Vector3d clamped =
        p.cwiseMax(m.options.workspace_min_m).cwiseMin(m.options.workspace_max_m);
    if (clamped != p)
      h.faults |= robot::kTargetUnreachable;
    else
      h.faults &= ~static_cast<std::uint32_t>(robot::kTargetUnreachable);
    target.translation() = clamped;
    const double opening =
        std::clamp(hc.finger_opening_m, h.geometry.min_opening_m, h.geometry.max_opening_m);
    h.motion.set_target(target, opening, hc.max_speed_m_s);
    h.stiffness = hc.stiffness;
    h.deadline.command_arrived(now_s);
    h.timed_out = false;
    h.faults &= ~static_cast<std::uint32_t>(robot::kCommandTimeout);
  }
  m.last_sequence = command.sequence_number;
}

void RobotWorld::step(double dt_s) {
  check(std::isfinite(dt_s) && dt_s >= 0, "step must be >= 0 s");
  Impl& m = *impl_;
  m.carry_s += dt_s;
  const double h = m.options.substep_s;
  while (m.carry_s >= h - 1e-12) {
    m.substep(h);
    m.carry_s -= h;
  }
}

double RobotWorld::time_s() const {
  return impl_->time_s;
}

robot::RobotState RobotWorld::robot_state() const {
  const Impl& m = *impl_;
  robot::RobotState state;
  state.time_s = m.time_s;
  state.last_command_sequence = m.last_sequence;
  for (const Hand& h : m.hands) {
    robot::HandState hs;
    hs.hand = h.side;
    hs.world_T_wrist = h.motion.world_T_wrist();
    hs.finger_opening_m = h.motion.opening_m();
    for (const Fingertip& t : h.tips) {
      robot::FingertipState ft;
      ft.position_m = t.centre_m;
      ft.in_contact = !t.contact_nodes.empty() || t.touches_table;
      ft.normal_force_n = ft.in_contact ? t.normal_force_n : 0.0;
      hs.fingertips.push_back(ft);
    }
    hs.reached = h.motion.reached();
    hs.moving = h.motion.moving();
    hs.holding = h.holding;
    hs.faults = h.faults;
    state.hands.push_back(hs);
  }
  return state;
}

sim::SheetMesh RobotWorld::sheet_mesh() const {
  const Impl& m = *impl_;
  sim::SheetMesh mesh;
  mesh.width_mm = m.options.sheet.width_mm;
  mesh.height_mm = m.options.sheet.height_mm;
  mesh.cols = m.cols;
  mesh.rows = m.rows;
  mesh.nodes_m.reserve(static_cast<std::size_t>(m.sheet->m_nodes.size()));
  for (int i = 0; i < m.sheet->m_nodes.size(); ++i)
    mesh.nodes_m.push_back(m.node_m(i));
  return mesh;
}

std::vector<sim::HandShape> RobotWorld::hand_shapes() const {
  const Impl& m = *impl_;
  std::vector<sim::HandShape> shapes;
  for (const Hand& h : m.hands) {
    sim::HandShape shape;
    const Eigen::Isometry3d wrist = h.motion.world_T_wrist();
    const double r = h.geometry.fingertip_radius_m;
    // Palm: a bar across the finger bases just below the wrist.
    const double half = 0.5 * h.motion.opening_m();
    shape.parts.push_back({wrist * Eigen::Vector3d(-half, 0, -0.02),
                           wrist * Eigen::Vector3d(half, 0, -0.02), 1.2 * r});
    for (std::size_t k = 0; k < h.tips.size(); ++k) {
      const robot::FingertipPlacement& f = h.geometry.fingertips[k];
      const Eigen::Vector3d base = wrist * Eigen::Vector3d(f.side * half, f.lateral_m, -0.02);
      shape.parts.push_back({base, h.tips[k].centre_m, 0.7 * r});          // finger
      shape.parts.push_back({h.tips[k].centre_m, h.tips[k].centre_m, r});  // fingertip
    }
    shape.grey = h.side == robot::HandSide::kRight ? 170.0 : 130.0;
    shapes.push_back(std::move(shape));
  }
  return shapes;
}

sim::WorldState RobotWorld::world_state() const {
  sim::WorldState state;
  state.time_s = time_s();
  state.sheet = sheet_mesh();
  state.hands = hand_shapes();
  return state;
}

int RobotWorld::sticking_nodes(std::optional<robot::HandSide> hand) const {
  return static_cast<int>(std::count_if(
      impl_->sticks.begin(), impl_->sticks.end(),
      [&](const Stick& s) { return s.hand >= 0 && (!hand || s.hand == static_cast<int>(*hand)); }));
}

int RobotWorld::anchored_nodes(robot::HandSide hand) const {
  return static_cast<int>(impl_->hands[static_cast<std::size_t>(hand)].anchored.size());
}

const RobotWorldOptions& RobotWorld::options() const {
  return impl_->options;
}

}  // namespace papertrack::robot_sim
