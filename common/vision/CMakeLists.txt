papertrack_library(vision
  SOURCES src/marker_detector.cpp
  DEPS papertrack::markers)
