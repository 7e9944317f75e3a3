# The wire's shared value types (Pose, QuatPose, Vec3, Face) and the libraries' (Eigen, markers),
# for the per-topic conversion pieces beside this folder.
papertrack_library(dds_values
  SOURCES src/convert_values.cpp
  DEPS papertrack::dds papertrack::markers Eigen3::Eigen)
