papertrack_library(vision
  SOURCES src/local_threshold.cpp src/median_filter.cpp src/region_graph.cpp
          src/marker_detector.cpp src/overlay.cpp src/image_io.cpp
  DEPS papertrack::markers opencv_core Eigen3::Eigen
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs)
# The hot loops are the product: optimise them fully even in RelWithDebInfo builds.
target_compile_options(papertrack_vision PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
