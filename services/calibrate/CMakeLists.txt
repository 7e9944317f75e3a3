# The frame layouts are papertrack-reconstruct's (frame_sets.cpp), read alike by both tools.
papertrack_executable(papertrack-calibrate
  SOURCES main.cpp ../reconstruct/frame_sets.cpp
  DEPS papertrack::cli papertrack::text papertrack::calibration papertrack::geometry papertrack::markers
       papertrack::vision papertrack::vision_io papertrack::estimation_vision
       opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
