papertrack_executable(papertrack-rig
  SOURCES main.cpp
  DEPS papertrack::cli papertrack::geometry papertrack::markers)
