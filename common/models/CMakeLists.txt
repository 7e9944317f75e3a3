# The paper models (docs/models.md): soft-max interpolation of marker planes, a Bullet soft body
# driven by a velocity P-controller, and an isometric mesh fitted by Ceres, behind one interface.
# Depends on estimation (marker poses), markers (the layout) and geometry (grid interpolation):
# no images, cameras or DDS.
# Bullet is private (only physics_model.cpp includes it). Debian's BulletConfig.cmake gives
# include dirs relative to BULLET_ROOT_DIR and plain library names; the single-precision build.
find_package(Bullet REQUIRED)
find_package(Ceres REQUIRED)
papertrack_library(models
  SOURCES src/surface_grid.cpp src/surface_pose.cpp src/softmax_model.cpp src/physics_model.cpp
          src/make_model.cpp src/single_view_depth.cpp src/node_confidence.cpp
          src/isometric_model.cpp src/isometric_problem.cpp src/isometric_gauss_newton.cpp
          src/isometric_ceres.cpp
  DEPS papertrack::estimation papertrack::markers papertrack::geometry Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres)
target_include_directories(papertrack_models SYSTEM PRIVATE ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIRS})
target_compile_definitions(papertrack_models PRIVATE ${BULLET_DEFINITIONS})
target_link_libraries(papertrack_models PRIVATE BulletSoftBody BulletDynamics BulletCollision
                      LinearMath)
