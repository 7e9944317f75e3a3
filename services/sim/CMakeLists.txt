papertrack_executable(papertrack-sim
  SOURCES main.cpp render_sequence.cpp
  DEPS papertrack::cli papertrack::sim papertrack::geometry papertrack::markers opencv_imgcodecs)
