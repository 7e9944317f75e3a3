papertrack_executable(papertrack
  SOURCES main.cpp launch.cpp demo.cpp
  DEPS papertrack::cli papertrack::process papertrack::service_support papertrack::dds
       papertrack::dds_paper3d papertrack::dds_world_state
       papertrack::sim papertrack::vision papertrack::evaluation papertrack::models papertrack::stats
       opencv_imgproc opencv_imgcodecs)
# The demo starts these: build them with it.
add_dependencies(papertrack papertrack-sim papertrack-capture papertrack-modeller)
