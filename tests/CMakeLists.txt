find_package(GTest REQUIRED)
include(GoogleTest)

# Test support: synthetic images with exact ground truth, shared by the unit tests.
file(GLOB support_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
if(support_sources)
  add_library(papertrack_test_support STATIC ${support_sources})
  target_compile_options(papertrack_test_support PRIVATE ${PAPERTRACK_WARNINGS})
  set(scope PUBLIC)
else()
  add_library(papertrack_test_support INTERFACE)
  set(scope INTERFACE)
endif()
target_include_directories(papertrack_test_support ${scope} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(papertrack_test_support ${scope} papertrack_all GTest::gtest ${OpenCV_LIBS})

# One executable per tests/unit/test_*.cpp, every test labelled "unit". The target
# papertrack_unit_tests builds them alone (the sanitizer pass of scripts/test.sh runs only them).
file(GLOB unit_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp)
add_custom_target(papertrack_unit_tests)
foreach(src ${unit_tests})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  add_dependencies(papertrack_unit_tests ${name})
  target_compile_options(${name} PRIVATE ${PAPERTRACK_WARNINGS})
  target_link_libraries(${name} PRIVATE papertrack_test_support GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PAPERTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}" PAPERTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS unit)
endforeach()
# Video files and V4L2 devices: OpenCV's videoio, which no other test loads (common/camera).
target_link_libraries(test_frame_sources PRIVATE papertrack::camera_devices)

# Tests of whole programs (command lines, files, exit codes).
file(GLOB tool_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cmake)
foreach(script ${tool_tests})
  include(${script})
endforeach()

# Tests that drive whole programs from C++ (spawn, read JSON), label "tool".
file(GLOB tool_cpp_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_*.cpp)
foreach(src ${tool_cpp_tests})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${PAPERTRACK_WARNINGS})
  target_link_libraries(${name} PRIVATE papertrack_test_support GTest::gtest_main
                        nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE
    PAPERTRACK_BINARY_DIR="${PROJECT_BINARY_DIR}" PAPERTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS tool)
endforeach()

# The closed loop in one process, world to cameras to tracker to controller (common/trials),
# label "loop": Release only, as the sanitizers would make each trial minutes long.
file(GLOB loop_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/loop/test_*.cpp)
foreach(src ${loop_tests})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${PAPERTRACK_WARNINGS})
  target_link_libraries(${name} PRIVATE papertrack_test_support GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS loop TIMEOUT 600)
endforeach()

# Tests with real processes over real DDS on loopback (label "integration").
file(GLOB integration_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*.cmake)
foreach(script ${integration_tests})
  include(${script})
endforeach()

# Fuzz harnesses: libFuzzer with PAPERTRACK_FUZZ, corpus replays (label "unit") otherwise.
add_subdirectory(fuzz)
