# Camera sources for the capture service (docs/sim.md, "Camera sources"): image folders and globs,
# video files and V4L2 devices behind one FrameSource interface. The synthetic source lives in sim.
find_package(OpenCV 4 REQUIRED COMPONENTS videoio)
papertrack_library(camera
  SOURCES src/frame_source.cpp src/pacing.cpp src/image_folder_source.cpp
          src/video_capture_source.cpp
  DEPS opencv_core
  PRIVATE_DEPS papertrack::vision papertrack::geometry opencv_videoio)
