# CameraInfo <-> geometry::PinholeCamera.
papertrack_library(dds_camera_info
  SOURCES src/convert_camera_info.cpp
  DEPS papertrack::dds_values papertrack::geometry)
