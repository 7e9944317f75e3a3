# Types that grow (issue 13): today's Paper3D against a process built from the previous IDL, both
# ways, over loopback DDS (label "integration"). Domain 230.
# The older side: its own generated type (same type name as idl/'s), Cyclone and cli only.
idlc_generate(TARGET paper3d_v1_idl FILES ${CMAKE_CURRENT_LIST_DIR}/paper3d_v1/papertrack_paper3d_v1.idl
              INCLUDES ${PROJECT_SOURCE_DIR}/idl DEFAULT_EXTENSIBILITY appendable)
add_executable(paper3d_v1_peer ${CMAKE_CURRENT_LIST_DIR}/paper3d_v1/paper3d_v1_peer.cpp)
# Our warnings for our C++ only (the generated C is compiled as papertrack::idl's is).
target_compile_options(paper3d_v1_peer PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${PAPERTRACK_WARNINGS}>)
target_link_libraries(paper3d_v1_peer PRIVATE paper3d_v1_idl papertrack::cli CycloneDDS::ddsc)
# papertrack_common.h (constants and value types, unchanged): the header only, not the library.
target_include_directories(paper3d_v1_peer PRIVATE ${PROJECT_BINARY_DIR}/idl)
add_dependencies(paper3d_v1_peer papertrack_idl_generated_generate)

add_executable(test_type_evolution ${CMAKE_CURRENT_LIST_DIR}/test_type_evolution.cpp)
target_compile_options(test_type_evolution PRIVATE ${PAPERTRACK_WARNINGS})
target_link_libraries(test_type_evolution PRIVATE papertrack_test_support GTest::gtest_main)
target_compile_definitions(test_type_evolution PRIVATE
  PAPERTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}" PAPERTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PEER_PROGRAM="$<TARGET_FILE:paper3d_v1_peer>")
add_dependencies(test_type_evolution paper3d_v1_peer)
gtest_discover_tests(test_type_evolution DISCOVERY_MODE PRE_TEST
                     PROPERTIES LABELS integration TIMEOUT 60)
