# DDS Security with real processes over loopback DDS (label "integration", docs/security.md):
# identities refused (expired, untrusted, revoked) or limited by their permissions, and the secured
# demo. Domain ids 141-147 (148 kept for the revocation tests, unused).
# The identities are made once by the fixture test security_identities
# (deploy/security/make_identities.sh --test-identities), which every test requires.
set(security_dir ${PROJECT_BINARY_DIR}/test_scratch/security_identities)
add_test(NAME security_identities
         COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/security/make_identities.sh --test-identities
                 ${security_dir})
set_tests_properties(security_identities PROPERTIES LABELS integration TIMEOUT 60
                     FIXTURES_SETUP security_identities)
add_executable(test_security ${CMAKE_CURRENT_LIST_DIR}/test_security.cpp)
target_compile_options(test_security PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(test_security PRIVATE papertrack_test_support GTest::gtest_main
                      nlohmann_json::nlohmann_json papertrack::process)
target_compile_definitions(test_security PRIVATE
  PAPERTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}" PAPERTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SECURITY_DIR="${security_dir}"
  MONITOR_PROGRAM="$<TARGET_FILE:papertrack-monitor>"
  WRITER_PROGRAM="$<TARGET_FILE:dds_test_writer>"
  SIM_PROGRAM="$<TARGET_FILE:papertrack-sim>"
  PAPERTRACK_PROGRAM="$<TARGET_FILE:papertrack>")
add_dependencies(test_security papertrack papertrack-monitor papertrack-sim dds_test_writer)
gtest_discover_tests(test_security DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS integration TIMEOUT 90 FIXTURES_REQUIRED security_identities)
