papertrack_executable(papertrack
  SOURCES main.cpp launch.cpp
  DEPS papertrack::cli papertrack::process papertrack::markers papertrack::vision papertrack::sim opencv_imgcodecs)
