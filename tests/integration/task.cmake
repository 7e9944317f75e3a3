# papertrack-task against the scripted pick-up world played by the test over loopback DDS
# (label "integration"). Domain ids 200-209.
add_executable(test_task ${CMAKE_CURRENT_LIST_DIR}/test_task.cpp)
target_compile_options(test_task PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(test_task PRIVATE papertrack_test_support GTest::gtest_main
                      nlohmann_json::nlohmann_json papertrack::process)
target_compile_definitions(test_task PRIVATE
  PAPERTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}" PAPERTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TASK_PROGRAM="$<TARGET_FILE:papertrack-task>"
  MONITOR_PROGRAM="$<TARGET_FILE:papertrack-monitor>")
add_dependencies(test_task papertrack-task papertrack-monitor)
gtest_discover_tests(test_task DISCOVERY_MODE PRE_TEST PROPERTIES LABELS integration TIMEOUT 150)
