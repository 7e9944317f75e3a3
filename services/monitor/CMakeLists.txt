papertrack_executable(papertrack-monitor
  SOURCES main.cpp
  DEPS papertrack::cli papertrack::stats papertrack::dds papertrack::dds_paper2d
       nlohmann_json::nlohmann_json)
