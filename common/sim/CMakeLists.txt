papertrack_library(sim
  SOURCES src/coverage_raster.cpp src/planar_view.cpp src/planar_render.cpp src/image_effects.cpp
          src/world_state.cpp
          src/mesh_render.cpp src/mesh_render_checks.cpp src/mesh_render_setup.cpp
          src/mesh_render_raster.cpp src/mesh_render_edges.cpp src/mesh_render_hands.cpp
          src/mesh_render_effects.cpp src/box_texture.cpp src/ray_table.cpp src/sensor_noise.cpp
          src/sheet_shapes.cpp src/hands.cpp src/sheet_raycast.cpp src/scenario.cpp
          src/ground_truth.cpp src/hiding.cpp src/synthetic_camera.cpp src/calibration_sequence.cpp
          src/recent_world.cpp
          src/random_scene.cpp
  DEPS papertrack::markers papertrack::geometry papertrack::camera opencv_core opencv_imgproc
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
# The renderer's noise loop vectorises only when std::sqrt need not set errno.
set_source_files_properties(src/sensor_noise.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
