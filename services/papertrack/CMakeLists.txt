find_package(nlohmann_json REQUIRED)
papertrack_executable(papertrack
  SOURCES main.cpp launch.cpp demo.cpp demo_options.cpp demo_plan.cpp demo_observers.cpp
          demo_report.cpp demo_pictures.cpp demo_security.cpp
  DEPS papertrack::cli papertrack::process papertrack::service_support papertrack::dds
       papertrack::dds_paper3d papertrack::dds_world_state papertrack::dds_robot
       papertrack::sim papertrack::vision papertrack::evaluation papertrack::models papertrack::stats
       papertrack::robot nlohmann_json::nlohmann_json opencv_imgproc opencv_imgcodecs)
# --secure runs the identities script of this source tree (docs/security.md).
target_compile_definitions(papertrack PRIVATE
  PAPERTRACK_SECURITY_SCRIPT="${PROJECT_SOURCE_DIR}/deploy/security/make_identities.sh")
# The demo starts these: build them with it.
add_dependencies(papertrack papertrack-sim papertrack-capture papertrack-modeller papertrack-task)
