# papertrack-sim run --robot as a robot driver over loopback DDS (label "integration"): the
# command deadline, a commanded hand reaching its target, malformed commands survived, a
# synthetic capture filming the robot world. Domain ids 210-213.
add_executable(test_robot_driver ${CMAKE_CURRENT_LIST_DIR}/test_robot_driver.cpp)
target_compile_options(test_robot_driver PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(test_robot_driver PRIVATE papertrack_test_support GTest::gtest_main
                      papertrack::dds papertrack::dds_robot papertrack::dds_detections
                      papertrack::process)
target_compile_definitions(test_robot_driver PRIVATE
  PAPERTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}" PAPERTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SIM_PROGRAM="$<TARGET_FILE:papertrack-sim>"
  CAPTURE_PROGRAM="$<TARGET_FILE:papertrack-capture>")
add_dependencies(test_robot_driver papertrack-sim papertrack-capture)
gtest_discover_tests(test_robot_driver DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS integration TIMEOUT 90)
