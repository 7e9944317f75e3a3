papertrack_executable(papertrack-detect
  SOURCES main.cpp detection_json.cpp
  DEPS papertrack::cli papertrack::stats papertrack::vision papertrack::vision_io
       nlohmann_json::nlohmann_json opencv_imgcodecs)
