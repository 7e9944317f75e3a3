# The simulated robot (docs/robot_sim.md): a Bullet soft-body sheet of its own on a table and two
# hands of kinematic rubber fingertips, driven by robot::RobotCommand and reporting
# robot::RobotState, producing the renderer's sim::SheetMesh and sim::HandShape. No DDS.
# Bullet is private (only robot_world.cpp includes it), linked as in common/models.
find_package(Bullet REQUIRED)
papertrack_library(robot_sim
  SOURCES src/hand_motion.cpp src/robot_world.cpp src/sheet_start.cpp
  DEPS papertrack::robot papertrack::sim papertrack::geometry Eigen3::Eigen)
target_include_directories(papertrack_robot_sim SYSTEM PRIVATE
                           ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIRS})
target_compile_definitions(papertrack_robot_sim PRIVATE ${BULLET_DEFINITIONS})
target_link_libraries(papertrack_robot_sim PRIVATE BulletSoftBody BulletDynamics BulletCollision
                      LinearMath)
