#include "papertrack/models/physics_model.hpp"

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletDynamics/ConstraintSolver/btSequentialImpulseConstraintSolver.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <BulletSoftBody/btSoftBody.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "papertrack/estimation/observation.hpp"
#include "papertrack/geometry/grid_interpolation.hpp"
#include "papertrack/models/softmax_model.hpp"
#include "papertrack/models/surface_grid.hpp"
#include "papertrack/models/surface_pose.hpp"

namespace papertrack::models {
namespace {

// Bullet works in centimetres here (header comment, docs/models.md).
constexpr double kUnitsPerMetre = 100.0;
// The table is a box, not a btStaticPlaneShape: the soft body's rigid contacts evaluate a sparse
// signed distance field by GJK, which only convex shapes have (a plane gives distance 0
// everywhere). The box's top face is planar, so the field is exact there at any voxel size.
constexpr double kTableHalfSizeM = 5.0;
constexpr double kTableHalfThicknessM = 0.5;
constexpr double kSdfVoxelM = 0.02;

btVector3 to_bullet(const Eigen::Vector3d& world_m) {
  return btVector3(static_cast<btScalar>(world_m.x() * kUnitsPerMetre),
                   static_cast<btScalar>(world_m.y() * kUnitsPerMetre),
                   static_cast<btScalar>(world_m.z() * kUnitsPerMetre));
}
Eigen::Vector3d from_bullet(const btVector3& v) {
  return Eigen::Vector3d(v.x(), v.y(), v.z()) / kUnitsPerMetre;
}

void check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("physics model: ") + what);
}

/// A paper point pulled to a world target: the four nodes of its cell with bilinear weights.
struct ControlPoint {
  geometry::BilinearStencil at;
  Eigen::Vector3d target_units = Eigen::Vector3d::Zero();
};

}  // namespace

struct PhysicsModel::Impl {
  markers::SheetLayout layout;
  PhysicsOptions options;
  std::vector<Eigen::Vector2d> centres_mm;
  std::vector<const markers::PlacedMarker*> placed;  // per marker of the state, ascending id
  SoftMaxModel initial_fit;
  PaperState state;

  // Bullet, owned here; the world holds raw pointers to the body and the table, which are
  // removed from it before anything is destroyed (~Impl).
  std::unique_ptr<btSoftBodyRigidBodyCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<btSoftRigidDynamicsWorld> world;
  std::unique_ptr<btBoxShape> table_shape;
  std::unique_ptr<btRigidBody> table;
  std::unique_ptr<btSoftBody> sheet;

  // Working memory.
  std::vector<ControlPoint> controls;
  std::vector<Eigen::Vector3d> node_velocity;
  std::vector<int> node_pulls;
  std::vector<estimation::MarkerPose> fused_poses;

  Impl(const markers::SheetLayout& l, const PhysicsOptions& o)
      : layout(l),
        options(o),
        // The input it gets has its single-view depths fused already.
        initial_fit(l, SoftMaxOptions{.sigma_mm = o.init_sigma_mm,
                                      .quads_per_marker = o.quads_per_marker,
                                      .single_view_depth = {.enabled = false}}) {
    centres_mm = marker_centres_mm(layout);
    for (const auto& s : initial_marker_states(layout))
      placed.push_back(layout.find(s.id));
    build();
  }

  ~Impl() { tear_down(); }

  void tear_down() {
    if (world && sheet) world->removeSoftBody(sheet.get());
    if (world && table) world->removeRigidBody(table.get());
    sheet.reset();
    table.reset();
    table_shape.reset();
    world.reset();
    solver.reset();
    broadphase.reset();
    dispatcher.reset();
    collision_config.reset();
  }

  int cols() const { return state.surface.cols; }
  int rows() const { return state.surface.rows; }

  void build() {
    tear_down();
    const Eigen::Vector2i size = grid_size_for(layout, options.quads_per_marker);
    state = PaperState{};
    state.kind = ModelKind::kPhysics;
    state.surface = make_paper_grid(layout.spec(), size.x(), size.y());
    state.markers = initial_marker_states(layout);
    state.world_T_sheet = sheet_frame(state.surface, layout.spec());
    state.face_up = face_up(state.world_T_sheet);
    initial_fit.reset();

    collision_config = std::make_unique<btSoftBodyRigidBodyCollisionConfiguration>();
    dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btSequentialImpulseConstraintSolver>();
    world = std::make_unique<btSoftRigidDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                       solver.get(), collision_config.get());
    const btScalar g = static_cast<btScalar>(-options.gravity_m_s2 * kUnitsPerMetre);
    world->setGravity(btVector3(0, 0, g));
    btSoftBodyWorldInfo& info = world->getWorldInfo();
    info.m_gravity = btVector3(0, 0, g);  // world.setGravity does not reach soft bodies
    info.air_density = 0;                 // no aerodynamics
    info.m_sparsesdf.setDefaultVoxelsz(static_cast<btScalar>(kSdfVoxelM * kUnitsPerMetre));
    info.m_sparsesdf.Reset();

    // The table: its top at z = -margin, so that nodes resting at one margin above it are at z = 0.
    const btScalar half = static_cast<btScalar>(kTableHalfSizeM * kUnitsPerMetre);
    const btScalar half_z = static_cast<btScalar>(kTableHalfThicknessM * kUnitsPerMetre);
    table_shape = std::make_unique<btBoxShape>(btVector3(half, half, half_z));
    table_shape->setMargin(0);  // the box is exactly its half extents
    btTransform table_pose;
    table_pose.setIdentity();
    table_pose.setOrigin(
        btVector3(0, 0, -half_z - static_cast<btScalar>(options.margin_m * kUnitsPerMetre)));
    btRigidBody::btRigidBodyConstructionInfo table_info(0, nullptr, table_shape.get());
    table_info.m_startWorldTransform = table_pose;
    table_info.m_friction = 1;
    table = std::make_unique<btRigidBody>(table_info);
    world->addRigidBody(table.get());

    build_sheet(info);
    world->addSoftBody(sheet.get());

    controls.clear();
    node_velocity.assign(state.surface.nodes_m.size(), Eigen::Vector3d::Zero());
    node_pulls.assign(state.surface.nodes_m.size(), 0);
  }

  void build_sheet(btSoftBodyWorldInfo& info) {
    const SurfaceGrid& grid = state.surface;
    const int n = static_cast<int>(grid.nodes_m.size());
    std::vector<btVector3> x(static_cast<std::size_t>(n));
    std::vector<btScalar> m(static_cast<std::size_t>(n),
                            static_cast<btScalar>(options.mass_kg / n));
    for (int i = 0; i < n; ++i)
      x[static_cast<std::size_t>(i)] = to_bullet(grid.nodes_m[static_cast<std::size_t>(i)]);
    sheet = std::make_unique<btSoftBody>(&info, n, x.data(), m.data());

    btSoftBody::Material* stretch = sheet->m_materials[0];
    stretch->m_kLST = static_cast<btScalar>(options.stretch_stiffness);
    stretch->m_kAST = 0;
    stretch->m_kVST = 0;
    const auto id = [&](int c, int r) { return r * cols() + c; };
    // Edges, then one diagonal per quad alternating in a checkerboard (no preferred shear
    // direction), two triangles per quad.
    for (int r = 0; r < rows(); ++r) {
      for (int c = 0; c < cols(); ++c) {
        if (c + 1 < cols()) sheet->appendLink(id(c, r), id(c + 1, r), stretch);
        if (r + 1 < rows()) sheet->appendLink(id(c, r), id(c, r + 1), stretch);
        if (c + 1 < cols() && r + 1 < rows()) {
          const int a = id(c, r), b = id(c + 1, r), cc = id(c + 1, r + 1), d = id(c, r + 1);
          if ((c + r) % 2 == 0) {
            sheet->appendLink(a, cc, stretch);
            sheet->appendFace(a, b, cc, stretch);
            sheet->appendFace(a, cc, d, stretch);
          } else {
            sheet->appendLink(b, d, stretch);
            sheet->appendFace(a, b, d, stretch);
            sheet->appendFace(b, cc, d, stretch);
          }
        }
      }
    }
    if (options.bending_distance >= 2) {
      // Bending links along the grid's rows, columns and both diagonals, spanning
      // bending_distance cells: a straight line of nodes resists folding. Cheaper than Bullet's
      // generateBendingConstraints (every pair within the distance in the link graph, ~2x the
      // links, and the link solver is most of an update's time).
      btSoftBody::Material* bending = sheet->appendMaterial();
      bending->m_kLST = static_cast<btScalar>(options.bending_stiffness);
      bending->m_kAST = 0;
      bending->m_kVST = 0;
      const int k = options.bending_distance;
      for (int r = 0; r < rows(); ++r) {
        for (int c = 0; c < cols(); ++c) {
          if (c + k < cols()) sheet->appendLink(id(c, r), id(c + k, r), bending);
          if (r + k < rows()) sheet->appendLink(id(c, r), id(c, r + k), bending);
          if (c + k < cols() && r + k < rows()) {
            sheet->appendLink(id(c, r), id(c + k, r + k), bending);
            sheet->appendLink(id(c + k, r), id(c, r + k), bending);
          }
        }
      }
    }
    btSoftBody::Config& cfg = sheet->m_cfg;
    cfg.piterations = options.position_iterations;
    cfg.kDP = static_cast<btScalar>(options.damping);
    cfg.kDF = static_cast<btScalar>(options.friction);
    cfg.kCHR = 1;  // rigid contacts fully resolved each substep
    cfg.kMT = 0;
    cfg.aeromodel = btSoftBody::eAeroModel::V_Point;
    cfg.collisions = btSoftBody::fCollision::SDF_RS;
    sheet->getCollisionShape()->setMargin(static_cast<btScalar>(options.margin_m * kUnitsPerMetre));
    sheet->setActivationState(DISABLE_DEACTIVATION);
    // Bullet takes rest lengths from the nodes' positions at the first step after links were
    // added (m_bUpdateRtCst); make them now, from the flat paper, so that the initial shape
    // placed before that step does not become the rest shape.
    sheet->updateConstants();
    sheet->m_bUpdateRtCst = false;
  }

  /// Puts every node at `nodes_m` at rest (never below the table).
  void place(const std::vector<Eigen::Vector3d>& nodes_m) {
    for (int i = 0; i < sheet->m_nodes.size(); ++i) {
      Eigen::Vector3d p = nodes_m[static_cast<std::size_t>(i)];
      p.z() = std::max(p.z(), 0.0);
      btSoftBody::Node& node = sheet->m_nodes[i];
      node.m_x = node.m_q = to_bullet(p);
      node.m_v = node.m_vn = node.m_f = btVector3(0, 0, 0);
    }
    sheet->updateBounds();
  }

  ControlPoint control_at(const Eigen::Vector2d& paper_mm, const Eigen::Vector3d& target_m) const {
    ControlPoint cp;
    cp.at = geometry::bilinear_stencil(regular_grid(state.surface), paper_mm);
    cp.target_units = target_m * kUnitsPerMetre;
    return cp;
  }

  void make_controls(std::span<const estimation::MarkerPose* const> seen) {
    controls.clear();
    const SurfaceGrid& grid = state.surface;
    for (const estimation::MarkerPose* pose : seen) {
      const markers::PlacedMarker* m = layout.find(pose->marker_id);
      const Eigen::Vector2d c(m->center_mm.x, m->center_mm.y);
      if (options.control == ControlPoints::kMarkerCentres) {
        controls.push_back(control_at(c, pose->center_m()));
        continue;
      }
      // Nodes inside the marker's rectangle, each its own control point (weight 1 on itself).
      for (std::size_t i = 0; i < grid.paper_mm.size(); ++i) {
        const Eigen::Vector2d d = grid.paper_mm[i] - c;
        if (std::abs(d.x()) > 0.5 * m->width_mm || std::abs(d.y()) > 0.5 * m->height_mm) continue;
        ControlPoint cp;
        cp.at.node = {static_cast<int>(i), static_cast<int>(i), static_cast<int>(i),
                      static_cast<int>(i)};
        cp.at.weight = {1, 0, 0, 0};
        cp.target_units = (pose->world_T_marker * estimation::marker_point_m(grid.paper_mm[i], c)) *
                          kUnitsPerMetre;
        controls.push_back(cp);
      }
    }
  }

  /// Eq. 2 before a substep: v = Kp (w - x) on the nodes of every control point (averaged where
  /// points share a node), minus the gravity the substep will add, so that a pulled node lands
  /// at x + Kp dt (w - x) exactly.
  void apply_controller(double dt) {
    const double kp = options.gain_dt / dt;
    std::fill(node_velocity.begin(), node_velocity.end(), Eigen::Vector3d::Zero());
    std::fill(node_pulls.begin(), node_pulls.end(), 0);
    for (const ControlPoint& cp : controls) {
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      for (int k = 0; k < 4; ++k) {
        const btVector3& p = sheet->m_nodes[cp.at.node[static_cast<std::size_t>(k)]].m_x;
        x += cp.at.weight[static_cast<std::size_t>(k)] * Eigen::Vector3d(p.x(), p.y(), p.z());
      }
      const Eigen::Vector3d v = kp * (cp.target_units - x);
      for (int k = 0; k < 4; ++k) {
        const int node = cp.at.node[static_cast<std::size_t>(k)];
        if (k > 0 && node == cp.at.node[0]) break;  // a single-node point
        node_velocity[static_cast<std::size_t>(node)] += v;
        ++node_pulls[static_cast<std::size_t>(node)];
      }
    }
    const btVector3 gravity_step = sheet->m_worldInfo->m_gravity * static_cast<btScalar>(dt);
    for (std::size_t i = 0; i < node_pulls.size(); ++i) {
      if (node_pulls[i] == 0) continue;
      const Eigen::Vector3d v = node_velocity[i] / node_pulls[i];
      sheet->m_nodes[static_cast<int>(i)].m_v =
          btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()),
                    static_cast<btScalar>(v.z())) -
          gravity_step;
    }
  }

  bool sheet_is_finite() const {
    for (int i = 0; i < sheet->m_nodes.size(); ++i) {
      const btVector3& p = sheet->m_nodes[i].m_x;
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) return false;
    }
    return true;
  }
};

PhysicsModel::PhysicsModel(const markers::SheetLayout& layout, const PhysicsOptions& o) {
  check(o.quads_per_marker >= 1, "quads_per_marker must be >= 1");
  check(o.substeps >= 1, "substeps must be >= 1");
  check(std::isfinite(o.update_period_s) && o.update_period_s > 0, "update_period_s must be > 0");
  check(std::isfinite(o.gain_dt) && o.gain_dt > 0 && o.gain_dt <= 1, "gain_dt must be in (0, 1]");
  check(std::isfinite(o.mass_kg) && o.mass_kg > 0, "mass_kg must be > 0");
  check(std::isfinite(o.gravity_m_s2) && o.gravity_m_s2 >= 0, "gravity_m_s2 must be >= 0");
  check(std::isfinite(o.margin_m) && o.margin_m > 0 && o.margin_m < 0.01,
        "margin_m must be in (0, 0.01)");
  check(o.position_iterations >= 1, "position_iterations must be >= 1");
  const auto unit = [](double k) { return std::isfinite(k) && k >= 0 && k <= 1; };
  check(
      unit(o.stretch_stiffness) && unit(o.bending_stiffness) && unit(o.damping) && unit(o.friction),
      "stiffness, damping and friction must be in [0, 1]");
  check(o.bending_distance >= 0, "bending_distance must be >= 0");
  check(std::isfinite(o.init_sigma_mm) && o.init_sigma_mm > 0, "init_sigma_mm must be > 0");
  impl_ = std::make_unique<Impl>(layout, o);
}

PhysicsModel::~PhysicsModel() = default;

const PaperState& PhysicsModel::state() const {
  return impl_->state;
}
const PhysicsOptions& PhysicsModel::options() const {
  return impl_->options;
}
void PhysicsModel::reset() {
  impl_->build();
}

const PaperState& PhysicsModel::update(const ModelInput& raw) {
  Impl& m = *impl_;
  const ModelInput input =
      with_single_view_depths(raw, m.layout, m.fused_poses, m.options.single_view_depth);
  const auto start = std::chrono::steady_clock::now();
  const auto finish = [&]() -> const PaperState& {
    m.state.update_duration_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return m.state;
  };

  std::vector<const estimation::MarkerPose*> seen;
  seen.reserve(input.poses.size());
  for (const auto& pose : input.poses) {
    if (!is_usable_pose(pose, m.layout)) continue;
    const bool duplicate = std::any_of(seen.begin(), seen.end(),
                                       [&](auto* s) { return s->marker_id == pose.marker_id; });
    if (!duplicate) seen.push_back(&pose);
  }
  if (seen.empty() || !std::isfinite(input.time_s)) {
    m.state.stale = true;
    return finish();
  }

  if (!m.state.initialised) {
    const PaperState& fit = m.initial_fit.update(input);
    m.place(fit.surface.nodes_m);
  }

  m.make_controls(seen);
  const double dt = m.options.update_period_s / m.options.substeps;
  for (int i = 0; i < m.options.substeps; ++i) {
    m.apply_controller(dt);
    m.world->stepSimulation(static_cast<btScalar>(dt), 0);  // one step of exactly dt
  }
  if (!m.sheet_is_finite()) {
    // Never seen in testing; if Bullet ever blows up, start again from the observation.
    m.build();
    m.state.stale = true;
    return finish();
  }

  SurfaceGrid& grid = m.state.surface;
  for (int i = 0; i < m.sheet->m_nodes.size(); ++i)
    grid.nodes_m[static_cast<std::size_t>(i)] = from_bullet(m.sheet->m_nodes[i].m_x);
  update_normals(grid);

  for (std::size_t k = 0; k < m.state.markers.size(); ++k) {
    MarkerState& s = m.state.markers[k];
    const auto it =
        std::find_if(seen.begin(), seen.end(), [&](auto* p) { return p->marker_id == s.id; });
    s.seen = it != seen.end();
    s.world_T_marker = s.seen ? (*it)->world_T_marker : surface_pose(grid, m.centres_mm[k]);
  }
  m.state.world_T_sheet = sheet_frame(grid, m.layout.spec());
  m.state.face_up = face_up(m.state.world_T_sheet);
  m.state.residual_rms_m = centre_residual_rms_m(grid, input.poses, m.layout);
  m.state.data_time_s = input.time_s;
  m.state.initialised = true;
  m.state.stale = false;
  ++m.state.updates;
  return finish();
}

}  // namespace papertrack::models
