# Libraries in dependency order; each has one job (docs/architecture.md).
add_subdirectory(cli)
add_subdirectory(stats)
add_subdirectory(text)
add_subdirectory(robot)
add_subdirectory(process)
add_subdirectory(markers)
add_subdirectory(geometry)
add_subdirectory(vision)
add_subdirectory(camera)
add_subdirectory(sim)
add_subdirectory(estimation)
add_subdirectory(calibration)
add_subdirectory(models)
add_subdirectory(robot_sim)
add_subdirectory(dds)
add_subdirectory(tracking)
add_subdirectory(evaluation)
add_subdirectory(task)
add_subdirectory(trials)

# Everything, for tests and tools that use the whole stack.
add_library(papertrack_all INTERFACE)
target_link_libraries(papertrack_all INTERFACE papertrack::cli papertrack::stats papertrack::text papertrack::robot papertrack::process papertrack::markers papertrack::markers_files
  papertrack::geometry papertrack::vision papertrack::vision_io
  papertrack::camera papertrack::sim papertrack::estimation papertrack::estimation_vision papertrack::calibration
  papertrack::models papertrack::robot_sim papertrack::tracking papertrack::evaluation papertrack::task papertrack::trials papertrack::dds
  papertrack::dds_values papertrack::dds_camera_info papertrack::dds_paper2d
  papertrack::dds_detections papertrack::dds_observations papertrack::dds_paper3d
  papertrack::dds_robot papertrack::dds_world_state)
