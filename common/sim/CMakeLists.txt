papertrack_library(sim
  SOURCES src/coverage_raster.cpp src/planar_view.cpp src/planar_render.cpp src/image_effects.cpp
          src/world_state.cpp
  DEPS papertrack::markers papertrack::geometry opencv_core opencv_imgproc)
