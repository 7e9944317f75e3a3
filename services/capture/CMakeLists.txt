papertrack_executable(papertrack-capture
  SOURCES main.cpp
  DEPS papertrack::service_support papertrack::dds papertrack::dds_camera_info
       papertrack::dds_detections papertrack::dds_world_state papertrack::camera papertrack::camera_devices
       papertrack::sim papertrack::vision papertrack::cli papertrack::process)
