# 3D estimation: marker poses from one or several calibrated views (docs/estimation.md).
# A library of its own, not part of geometry, so that Ceres (slow to compile, heavy to link) stays
# out of everything that only needs cameras; Ceres is private and included by one .cpp.
# Depends on geometry and markers only: no images, no detector, no DDS.
find_package(Ceres REQUIRED)
papertrack_library(estimation
  SOURCES src/observation.cpp src/planar_pose.cpp src/pose_refine.cpp src/ceres_refine.cpp
          src/triangulation.cpp src/absolute_orientation.cpp src/pose_estimator.cpp
          src/latest_observations.cpp
  DEPS papertrack::geometry papertrack::markers Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres)

# The adapter from the detector's DetectedMarker: its own small library, so that estimation
# itself never depends on vision.
add_subdirectory(vision_bridge)
