papertrack_library(markers
  SOURCES src/codes.cpp src/marker_geometry.cpp src/sheet_layout.cpp src/sheet_artwork.cpp
          src/sheet_render.cpp src/sheet_pdf.cpp
  DEPS opencv_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json papertrack::text)

# Writing the sheet's files (PNG through OpenCV's imgcodecs): a library of its own, because
# imgcodecs brings GDAL and some 150 shared libraries, about 0.3 s at every process start, which
# services that only need the layout (the modeller) should not pay.
papertrack_library(markers_files
  SOURCES src/sheet_files.cpp
  DEPS papertrack::markers
  PRIVATE_DEPS opencv_imgcodecs)
