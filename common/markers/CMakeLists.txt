papertrack_library(markers
  SOURCES src/codes.cpp src/marker_geometry.cpp src/sheet_layout.cpp
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
