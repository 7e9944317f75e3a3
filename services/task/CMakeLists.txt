papertrack_executable(papertrack-task
  SOURCES main.cpp
  DEPS papertrack::service_support papertrack::dds papertrack::dds_paper3d papertrack::dds_robot
       papertrack::task papertrack::stats papertrack::cli)
