papertrack_library(sim
  SOURCES src/coverage_raster.cpp src/planar_view.cpp src/planar_render.cpp src/image_effects.cpp
  DEPS papertrack::markers opencv_core opencv_imgproc)
