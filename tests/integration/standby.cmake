# Hot standby of the modeller (issue 13) over real processes (label "integration"): loopback
# (domain 231) and across network namespaces with the primary's link cut (test_multihost's hosts,
# domain 232, skipped without root).
add_executable(test_standby ${CMAKE_CURRENT_LIST_DIR}/test_standby.cpp)
target_compile_options(test_standby PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(test_standby PRIVATE papertrack_test_support GTest::gtest_main)
target_compile_definitions(test_standby PRIVATE
  PAPERTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}" PAPERTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_standby papertrack-sim papertrack-capture papertrack-modeller)
gtest_discover_tests(test_standby DISCOVERY_MODE PRE_TEST PROPERTIES LABELS integration TIMEOUT 90)
