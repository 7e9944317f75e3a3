# Rig calibration from the marker sheet (docs/calibration.md): initial intrinsics with OpenCV's
# calib3d, the joint bundle adjustment with Ceres (private, one .cpp). Offline: no images, no DDS.
find_package(Ceres REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d)
papertrack_library(calibration
  SOURCES src/rig_calibration.cpp src/bundle_adjustment.cpp
  DEPS papertrack::estimation papertrack::geometry Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres opencv_core opencv_calib3d)
