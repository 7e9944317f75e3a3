# papertrack-rig: the rigs it writes (identical to deploy/rig/default and deploy/rig/pickup), its check report,
# and its answers to bad command lines. The runner script lives in tools/rig/.

set(rig_runner ${CMAKE_CURRENT_LIST_DIR}/rig/run_rig.cmake)
set(rig_out ${CMAKE_CURRENT_BINARY_DIR}/tool_scratch/rig)
set(rig_committed ${PROJECT_SOURCE_DIR}/deploy/rig/default)

# rig_tool_test(NAME RC <exit code> [STDERR <regex>] [STDOUT <regex>] [CLEAN <dir>]
#               [SAME_AS <dir> FILES <dir>] ARGS ...)
function(rig_tool_test name)
  cmake_parse_arguments(T "" "RC;STDERR;STDOUT;CLEAN;SAME_AS;FILES" "ARGS" ${ARGN})
  string(REPLACE ";" "|" args "${T_ARGS}")
  add_test(NAME rig_tool.${name}
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:papertrack-rig> "-DARGS=${args}"
                   -DEXPECT_RC=${T_RC} "-DEXPECT_STDERR=${T_STDERR}" "-DEXPECT_STDOUT=${T_STDOUT}"
                   -DCLEAN=${T_CLEAN} -DSAME_AS=${T_SAME_AS} -DFILES=${T_FILES} -P ${rig_runner})
  set_tests_properties(rig_tool.${name} PROPERTIES LABELS tool)
endfunction()

# The committed default rig is exactly what the generator writes.
rig_tool_test(make_default RC 0 STDOUT "wrote the default rig, 5 cameras at 15 Hz"
              CLEAN ${rig_out}/default SAME_AS ${rig_committed} FILES ${rig_out}/default
              ARGS make --out ${rig_out}/default)
rig_tool_test(make_30hz RC 0 STDOUT "wrote the default rig, 5 cameras at 30 Hz" CLEAN ${rig_out}/fast
              ARGS make --out=${rig_out}/fast --fps 30)
# ... and so is the pick-up rig (deploy/rig/pickup).
rig_tool_test(make_pickup RC 0 STDOUT "wrote the pickup rig, 5 cameras at 15 Hz"
              CLEAN ${rig_out}/pickup SAME_AS ${PROJECT_SOURCE_DIR}/deploy/rig/pickup
              FILES ${rig_out}/pickup ARGS make --design pickup --out ${rig_out}/pickup)
rig_tool_test(check_pickup RC 0 STDOUT "cam4 +sees"
              ARGS check ${PROJECT_SOURCE_DIR}/deploy/rig/pickup)
rig_tool_test(make_unknown_design RC 2 STDERR "--design must be default or pickup, got 'ring'"
              ARGS make --out ${rig_out}/x --design ring)
rig_tool_test(check_default RC 0 STDOUT "fewest cameras seeing a sheet whole: [2-5]"
              ARGS check ${rig_committed})
rig_tool_test(help RC 0 STDOUT "Usage: papertrack-rig make --out DIR" ARGS --help)

rig_tool_test(no_command RC 2 STDERR "expected a command: make or check")
rig_tool_test(unknown_command RC 2 STDERR "unknown command 'build'" ARGS build)
rig_tool_test(make_without_out RC 2 STDERR "--out is required" ARGS make)
rig_tool_test(make_fps_20 RC 2 STDERR "--fps must be 15 or 30, got 20"
              ARGS make --out ${rig_out}/x --fps 20)
rig_tool_test(make_fps_text RC 2 STDERR "--fps" ARGS make --out ${rig_out}/x --fps fast)
rig_tool_test(make_extra_argument RC 2 STDERR "unexpected argument 'extra'"
              ARGS make --out ${rig_out}/x extra)
rig_tool_test(unknown_flag RC 2 STDERR "unknown option --lens" ARGS make --out ${rig_out}/x
              --lens 6mm)
rig_tool_test(check_without_folder RC 2 STDERR "check needs one rig folder" ARGS check)
rig_tool_test(check_missing_folder RC 1 STDERR "not a folder" ARGS check ${rig_out}/absent)
rig_tool_test(check_empty_folder RC 1 STDERR "no camera files" CLEAN ${rig_out}/empty
              ARGS check ${rig_out}/empty)
rig_tool_test(make_unwritable RC 1 STDERR "cannot create folder"
              ARGS make --out /proc/papertrack_rig_cannot_exist)
