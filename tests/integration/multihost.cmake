# Several hosts on one machine (network namespaces made by the test itself, unicast DDS between
# them): label "integration". Needs root for `ip netns`; skips itself otherwise.
add_executable(test_multihost ${CMAKE_CURRENT_LIST_DIR}/test_multihost.cpp)
target_compile_options(test_multihost PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(test_multihost PRIVATE papertrack_test_support GTest::gtest_main)
target_compile_definitions(test_multihost PRIVATE
  PAPERTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}" PAPERTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_multihost papertrack-sim papertrack-capture papertrack-modeller
                 papertrack-monitor papertrack-task)
gtest_discover_tests(test_multihost DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS integration TIMEOUT 120)
