# Project-wide compile settings, applied per target so that third-party headers (imported
# targets, treated as system headers) never trip our warnings.

set(PAPERTRACK_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wconversion
    -Wno-sign-conversion)
if(PAPERTRACK_WERROR)
  list(APPEND PAPERTRACK_WARNINGS -Werror)
endif()

if(PAPERTRACK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  # GCC 12's flow analysis sees through the sanitizers' instrumentation poorly and reports
  # std::regex and std::function internals as maybe-uninitialized; the Release build keeps
  # that warning as an error for our code.
  list(APPEND PAPERTRACK_WARNINGS -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

if(PAPERTRACK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PAPERTRACK_FUZZ needs clang (CC=clang CXX=clang++): libFuzzer is clang's")
  endif()
  # Coverage for libFuzzer in every library a harness links; the harnesses add -fsanitize=fuzzer.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# papertrack_library(NAME SOURCES... DEPS...): a library of common/, include dir "include".
function(papertrack_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(papertrack_${name} ${ARG_SOURCES})
  add_library(papertrack::${name} ALIAS papertrack_${name})
  target_include_directories(papertrack_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_options(papertrack_${name} PRIVATE ${PAPERTRACK_WARNINGS})
  target_link_libraries(papertrack_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# papertrack_executable(NAME SOURCES... DEPS...): a program of services/ or a tool.
function(papertrack_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${PAPERTRACK_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
endfunction()
