find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${PAPERTRACK_WARNINGS})
  target_link_libraries(${name} PRIVATE papertrack_all benchmark::benchmark)
endforeach()

# The detector's anchors (docs/benchmarks.md): OpenCV ArUco (libopencv-contrib-dev) and AprilTag 3.
if(TARGET detector_bench)
  find_package(OpenCV 4 REQUIRED COMPONENTS aruco imgcodecs)
  find_package(apriltag REQUIRED)
  target_link_libraries(detector_bench PRIVATE opencv_aruco opencv_imgcodecs apriltag::apriltag)
endif()

# 3D estimation takes its scenes from the tests' ground-truth helpers (tests/support/pose_truth.hpp).
add_executable(pose_accuracy pose_accuracy.cpp)
target_compile_options(pose_accuracy PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(pose_accuracy PRIVATE papertrack_all)
foreach(target pose_bench pose_accuracy models_bench task_bench)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endforeach()

# Measured harnesses (print tables for docs/, not Google Benchmark).
add_executable(detector_accuracy detector_accuracy.cpp)
target_compile_options(detector_accuracy PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(detector_accuracy PRIVATE papertrack_all)
add_executable(camera_blur_accuracy camera_blur_accuracy.cpp)
target_compile_options(camera_blur_accuracy PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(camera_blur_accuracy PRIVATE papertrack_all opencv_imgcodecs)
add_executable(world_detection_accuracy world_detection_accuracy.cpp)
target_compile_options(world_detection_accuracy PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(world_detection_accuracy PRIVATE papertrack_all)

# The paper models over every scenario and occlusion level (docs/accuracy.md, "Paper models").
add_executable(model_accuracy model_accuracy.cpp)
target_compile_options(model_accuracy PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(model_accuracy PRIVATE papertrack_all papertrack::tracking opencv_imgcodecs)

# DDS round trips through papertrack::dds beside ddsperf (cyclonedds-tools), same config and size.
add_executable(dds_latency dds_latency.cpp)
target_compile_options(dds_latency PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(dds_latency PRIVATE papertrack::dds papertrack::dds_detections
                      papertrack::dds_paper3d papertrack::cli papertrack::stats
                      papertrack::process)
target_compile_definitions(dds_latency PRIVATE PAPERTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The rig calibration against the truth and OpenCV's anchor (docs/calibration.md).
add_executable(calibration_accuracy calibration_accuracy.cpp)
target_compile_options(calibration_accuracy PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(calibration_accuracy PRIVATE papertrack_all papertrack::calibration opencv_calib3d
                      nlohmann_json::nlohmann_json)

# The pick-up's seeded trials, in process and through the services (docs/pickup.md).
add_executable(pickup_eval pickup_eval.cpp)
target_compile_options(pickup_eval PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(pickup_eval PRIVATE papertrack_all papertrack::trials opencv_imgcodecs
                      nlohmann_json::nlohmann_json)

# A harness that runs the tracking system of tests/support/standby_system.hpp (the services of
# this build, as real processes) and measures it with its own subscriber.
function(papertrack_system_harness name)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${PAPERTRACK_WARNINGS})
  target_link_libraries(${name} PRIVATE papertrack_all)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    PAPERTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}" PAPERTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} papertrack-sim papertrack-capture papertrack-modeller)
endfunction()

# The hot standby's failover over real processes (docs/benchmarks.md, "Hot standby"), the system
# shared with tests/integration/test_standby.
papertrack_system_harness(standby_failover)

# The paper models on random still sheets, first frame and settled (docs/accuracy.md, "Random
# scenes").
add_executable(random_model_accuracy random_model_accuracy.cpp)
target_compile_options(random_model_accuracy PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(random_model_accuracy PRIVATE papertrack_all papertrack::tracking)

# Endurance and faults over real processes (docs/reliability.md, "Endurance and faults"): the
# same system, soaked and faulted.
papertrack_system_harness(endurance)

# The detector against the viewing angle (docs/accuracy.md, "Markers seen obliquely").
add_executable(view_angle_accuracy view_angle_accuracy.cpp)
target_compile_options(view_angle_accuracy PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(view_angle_accuracy PRIVATE papertrack_all)
