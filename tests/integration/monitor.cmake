# papertrack-monitor against real publisher processes over loopback DDS (label "integration").
add_executable(dds_test_writer ${CMAKE_CURRENT_LIST_DIR}/dds_test_writer.cpp)
target_compile_options(dds_test_writer PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(dds_test_writer PRIVATE papertrack::dds papertrack::dds_detections
                      papertrack::dds_paper3d papertrack::dds_robot papertrack::cli)

add_executable(test_monitor ${CMAKE_CURRENT_LIST_DIR}/test_monitor.cpp)
target_compile_options(test_monitor PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(test_monitor PRIVATE papertrack_test_support GTest::gtest_main
                      nlohmann_json::nlohmann_json papertrack::process)
target_compile_definitions(test_monitor PRIVATE
  PAPERTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}" PAPERTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MONITOR_PROGRAM="$<TARGET_FILE:papertrack-monitor>"
  WRITER_PROGRAM="$<TARGET_FILE:dds_test_writer>")
add_dependencies(test_monitor papertrack-monitor dds_test_writer)
gtest_discover_tests(test_monitor DISCOVERY_MODE PRE_TEST PROPERTIES LABELS integration TIMEOUT 90)
