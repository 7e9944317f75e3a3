# Runs papertrack-rig once and checks its exit code and output.
# -DEXE, -DARGS ("|"-separated), -DEXPECT_RC, optional -DEXPECT_STDERR / -DEXPECT_STDOUT (regexes),
# -DCLEAN=<dir> (emptied, and created, before the run), -DSAME_AS=<dir> with -DFILES=<dir>: every
# file of SAME_AS must be byte-identical in FILES, and FILES must hold no others.

string(REPLACE "|" ";" args "${ARGS}")
if(CLEAN)
  file(REMOVE_RECURSE "${CLEAN}")
  file(MAKE_DIRECTORY "${CLEAN}")
endif()
execute_process(COMMAND "${EXE}" ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT rc STREQUAL "${EXPECT_RC}")
  message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT_RC}\nstdout: ${out}\nstderr: ${err}")
endif()
if(EXPECT_STDERR AND NOT err MATCHES "${EXPECT_STDERR}")
  message(FATAL_ERROR "stderr does not match '${EXPECT_STDERR}':\n${err}")
endif()
if(EXPECT_STDOUT AND NOT out MATCHES "${EXPECT_STDOUT}")
  message(FATAL_ERROR "stdout does not match '${EXPECT_STDOUT}':\n${out}")
endif()
if(NOT EXPECT_RC STREQUAL "0")
  string(REGEX MATCHALL "\n" newlines "${err}")
  list(LENGTH newlines lines)
  if(NOT lines EQUAL 1 OR NOT err MATCHES "^papertrack-rig: ")
    message(FATAL_ERROR "expected one 'papertrack-rig: ...' line, got:\n${err}")
  endif()
endif()

if(SAME_AS)
  file(GLOB expected RELATIVE "${SAME_AS}" "${SAME_AS}/*")
  file(GLOB written RELATIVE "${FILES}" "${FILES}/*")
  list(SORT expected)
  list(SORT written)
  if(NOT expected STREQUAL written)
    message(FATAL_ERROR "wrote [${written}], expected [${expected}]")
  endif()
  foreach(name ${expected})
    execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${SAME_AS}/${name}"
                            "${FILES}/${name}" RESULT_VARIABLE differs)
    if(differs)
      message(FATAL_ERROR "${FILES}/${name} differs from ${SAME_AS}/${name}: regenerate with "
                          "papertrack-rig make [--design D] --out deploy/rig/D (docs/rig.md)")
    endif()
  endforeach()
endif()
