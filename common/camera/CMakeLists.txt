# Camera sources for the capture service (docs/sim.md, "Camera sources").
# camera: the FrameSource interface, specs and pacing; light, in papertrack_all.
# camera_devices: image folders (imgcodecs), video files and V4L2 devices (videoio), and
# make_frame_source.
# videoio brings FFmpeg, GStreamer and more (some 220 shared libraries, ~0.5 s at every process
# start), so only the programs and tests that open real sources link it.
find_package(Threads REQUIRED)
papertrack_library(camera
  SOURCES src/frame_source.cpp src/pacing.cpp src/preloaded_source.cpp src/read_ahead_source.cpp
  DEPS opencv_core
  PRIVATE_DEPS Threads::Threads)

find_package(OpenCV 4 REQUIRED COMPONENTS videoio)
papertrack_library(camera_devices
  SOURCES src/image_folder_source.cpp src/video_capture_source.cpp src/make_frame_source.cpp
  DEPS papertrack::camera
  PRIVATE_DEPS papertrack::vision_io papertrack::text opencv_videoio)
