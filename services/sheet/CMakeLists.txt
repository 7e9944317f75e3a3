papertrack_executable(papertrack-sheet
  SOURCES main.cpp
  DEPS papertrack::cli papertrack::markers papertrack::markers_files)
