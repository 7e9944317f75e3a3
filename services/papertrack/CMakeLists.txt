papertrack_executable(papertrack
  SOURCES main.cpp
  DEPS papertrack::cli papertrack::markers papertrack::vision papertrack::sim opencv_imgcodecs)
