# Cameras, calibration files, rigs, and bilinear interpolation on regular node grids (shared by
# models and sim). Depends on Eigen and OpenCV (and privately stats, for the coverage report's
# medians, and yaml-cpp) only: no DDS, vision, images.
# OpenCV is public so that tests and tools can compare against cv::projectPoints and friends.
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d)
# yaml-cpp reads the calibration files (src/yaml_storage.hpp says why not OpenCV's parser).
find_package(yaml-cpp REQUIRED)
papertrack_library(geometry
  SOURCES src/camera.cpp src/calibration_io.cpp src/camera_rig.cpp src/rig_coverage.cpp
          src/default_rig.cpp src/yaml_storage.cpp src/grid_interpolation.cpp
  DEPS Eigen3::Eigen opencv_core opencv_calib3d
  PRIVATE_DEPS papertrack::stats papertrack::text yaml-cpp)
