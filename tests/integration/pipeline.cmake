# The services end to end over loopback DDS (label "integration"): papertrack-sim run, five
# papertrack-capture, papertrack-modeller, and their errors. Domain ids 170-189.
foreach(name test_pipeline test_service_errors)
  add_executable(${name} ${CMAKE_CURRENT_LIST_DIR}/${name}.cpp)
  target_compile_options(${name} PRIVATE ${PAPERTRACK_WARNINGS})
  target_link_libraries(${name} PRIVATE papertrack_test_support GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PAPERTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}" PAPERTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SIM_PROGRAM="$<TARGET_FILE:papertrack-sim>"
    CAPTURE_PROGRAM="$<TARGET_FILE:papertrack-capture>"
    MODELLER_PROGRAM="$<TARGET_FILE:papertrack-modeller>"
    PAPERTRACK_PROGRAM="$<TARGET_FILE:papertrack>")
  add_dependencies(${name} papertrack papertrack-sim papertrack-capture papertrack-modeller)
endforeach()
# One system for the whole executable (its tests run in order against it): one ctest entry.
add_test(NAME integration_pipeline COMMAND test_pipeline)
set_tests_properties(integration_pipeline PROPERTIES LABELS integration TIMEOUT 150)
gtest_discover_tests(test_service_errors DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS integration TIMEOUT 60)
