papertrack_executable(papertrack-monitor
  SOURCES main.cpp
  DEPS papertrack::cli papertrack::stats papertrack::dds nlohmann_json::nlohmann_json)
