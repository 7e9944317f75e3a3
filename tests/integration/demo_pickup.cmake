# `papertrack demo --task pickup` through the real services to the left hand's pinch (label
# "integration"). Domain ids 220-222.
add_executable(test_demo_pickup ${CMAKE_CURRENT_LIST_DIR}/test_demo_pickup.cpp)
target_compile_options(test_demo_pickup PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(test_demo_pickup PRIVATE papertrack_test_support GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(test_demo_pickup PRIVATE
  PAPERTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}" PAPERTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PAPERTRACK_PROGRAM="$<TARGET_FILE:papertrack>")
add_dependencies(test_demo_pickup papertrack papertrack-sim papertrack-capture papertrack-modeller
                 papertrack-task)
gtest_discover_tests(test_demo_pickup DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS integration TIMEOUT 220)
