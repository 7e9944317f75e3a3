papertrack_executable(papertrack-reconstruct
  SOURCES main.cpp frame_sets.cpp state_json.cpp
  DEPS papertrack::cli papertrack::text papertrack::geometry papertrack::vision papertrack::vision_io
       papertrack::estimation_vision
       papertrack::tracking nlohmann_json::nlohmann_json)
