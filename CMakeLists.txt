cmake_minimum_required(VERSION 3.25)
# C is enabled for Cyclone DDS's generated code and C API.
project(papertrack VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PAPERTRACK_WERROR "Treat warnings as errors" OFF)
option(PAPERTRACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PAPERTRACK_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; scripts/fuzz.sh)" OFF)
option(PAPERTRACK_BUILD_TESTS "Build the tests" ON)
option(PAPERTRACK_BUILD_BENCH "Build the benchmarks" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/PapertrackTargets.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json 3 REQUIRED)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(services)

if(PAPERTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PAPERTRACK_BUILD_BENCH AND NOT PAPERTRACK_SANITIZE AND NOT PAPERTRACK_FUZZ)
  add_subdirectory(bench)
endif()
