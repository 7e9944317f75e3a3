find_package(nlohmann_json REQUIRED)
papertrack_executable(papertrack
  SOURCES main.cpp launch.cpp demo.cpp demo_options.cpp demo_plan.cpp demo_observers.cpp
          demo_report.cpp demo_pictures.cpp
  DEPS papertrack::cli papertrack::process papertrack::service_support papertrack::dds
       papertrack::dds_paper3d papertrack::dds_world_state papertrack::dds_robot
       papertrack::sim papertrack::vision papertrack::evaluation papertrack::models papertrack::stats
       papertrack::robot nlohmann_json::nlohmann_json opencv_imgproc opencv_imgcodecs)
# The demo starts these: build them with it.
add_dependencies(papertrack papertrack-sim papertrack-capture papertrack-modeller papertrack-task)
