# The paper models (docs/models.md): soft-max interpolation of marker planes, a Bullet soft body
# driven by a velocity P-controller, and an isometric mesh fitted by Ceres, behind one interface.
# Depends on estimation (marker poses) and markers (the layout): no images, cameras or DDS.
find_package(Ceres REQUIRED)
papertrack_library(models
  SOURCES src/surface_grid.cpp
          src/isometric_model.cpp src/isometric_problem.cpp src/isometric_gauss_newton.cpp
          src/isometric_ceres.cpp
  DEPS papertrack::estimation papertrack::markers Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres)
