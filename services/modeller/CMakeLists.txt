papertrack_executable(papertrack-modeller
  SOURCES main.cpp
  DEPS papertrack::service_support papertrack::dds papertrack::tracking papertrack::models
       papertrack::estimation_vision papertrack::cli)
