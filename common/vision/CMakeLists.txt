papertrack_library(vision
  SOURCES src/local_threshold.cpp src/median_filter.cpp src/region_graph.cpp
          src/marker_detector.cpp src/motion_deblur.cpp src/overlay.cpp
  DEPS papertrack::markers opencv_core Eigen3::Eigen
  PRIVATE_DEPS opencv_imgproc)
# The hot loops are the product: optimise them fully even in RelWithDebInfo builds.
target_compile_options(papertrack_vision PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)

# Reading image files (image_io.hpp) through OpenCV's imgcodecs, apart from the detector for the
# same reason as markers_files: programs that never read a file stay light to start.
papertrack_library(vision_io
  SOURCES src/image_io.cpp
  DEPS papertrack::vision opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs)
