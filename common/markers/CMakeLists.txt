papertrack_library(markers
  SOURCES src/codes.cpp src/marker_geometry.cpp src/sheet_layout.cpp src/sheet_artwork.cpp
          src/sheet_render.cpp src/sheet_pdf.cpp src/sheet_files.cpp
  DEPS opencv_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_imgcodecs)
