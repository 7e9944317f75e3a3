papertrack_executable(papertrack-modeller
  SOURCES main.cpp
  DEPS papertrack::service_support papertrack::dds papertrack::dds_camera_info
       papertrack::dds_paper2d papertrack::dds_observations papertrack::dds_paper3d
       papertrack::tracking papertrack::models papertrack::cli)
