papertrack_executable(papertrack-sim
  SOURCES main.cpp render_sequence.cpp render_calibration.cpp mosaic.cpp live.cpp robot_live.cpp sim_flags.cpp
  DEPS papertrack::cli papertrack::stats papertrack::sim papertrack::vision papertrack::geometry papertrack::markers opencv_imgcodecs
       papertrack::service_support papertrack::dds papertrack::dds_world_state papertrack::dds_robot papertrack::robot_sim
       papertrack::process nlohmann_json::nlohmann_json)
