papertrack_executable(papertrack-capture
  SOURCES main.cpp
  DEPS papertrack::service_support papertrack::dds papertrack::camera papertrack::camera_devices
       papertrack::sim papertrack::vision papertrack::cli papertrack::process)
