# The paper models (docs/models.md): soft-max interpolation of marker planes, a Bullet soft body
# driven by a velocity P-controller, and an isometric mesh fitted by Ceres, behind one interface.
# Depends on estimation (marker poses) and markers (the layout): no images, cameras or DDS.
papertrack_library(models
  SOURCES src/surface_grid.cpp
  DEPS papertrack::estimation papertrack::markers Eigen3::Eigen)
