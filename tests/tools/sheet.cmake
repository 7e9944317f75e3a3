# papertrack-sheet: the files it writes, and its answers to bad command lines.
# The runner scripts live in tools/sheet/ (this folder's *.cmake files are all included).

set(sheet_runner ${CMAKE_CURRENT_LIST_DIR}/sheet/run_sheet.cmake)
set(sheet_out ${CMAKE_CURRENT_BINARY_DIR}/tool_scratch/sheet)
find_program(PAPERTRACK_QPDF qpdf)
find_program(PAPERTRACK_PDFINFO pdfinfo)

# sheet_tool_test(NAME RC <exit code> [STDERR <regex>] [STDOUT <regex>] [FILES <dir>] ARGS ...)
function(sheet_tool_test name)
  cmake_parse_arguments(T "" "RC;STDERR;STDOUT;FILES" "ARGS" ${ARGN})
  string(REPLACE ";" "|" args "${T_ARGS}")  # one -D value; the runner splits it again
  add_test(NAME sheet_tool.${name}
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:papertrack-sheet> "-DARGS=${args}"
                   -DEXPECT_RC=${T_RC} "-DEXPECT_STDERR=${T_STDERR}" "-DEXPECT_STDOUT=${T_STDOUT}"
                   -DEXPECT_FILES=${T_FILES} -DQPDF=${PAPERTRACK_QPDF} -DPDFINFO=${PAPERTRACK_PDFINFO}
                   -P ${sheet_runner})
  set_tests_properties(sheet_tool.${name} PROPERTIES LABELS tool)
endfunction()

sheet_tool_test(default_a4 RC 0 FILES ${sheet_out}/default ARGS --out ${sheet_out}/default)
sheet_tool_test(letter_4x5_150dpi RC 0 FILES ${sheet_out}/letter/nested
                ARGS --out ${sheet_out}/letter/nested --paper letter --grid 4x5 --dpi 150)
sheet_tool_test(custom_paper RC 0 FILES ${sheet_out}/custom
                ARGS --out ${sheet_out}/custom --paper 200x250_mm --dpi 72)
sheet_tool_test(a3_6x10 RC 0 FILES ${sheet_out}/a3 ARGS --out ${sheet_out}/a3 --paper a3 --grid 6x10
                --dpi 50)
sheet_tool_test(help RC 0 STDOUT "Usage: papertrack-sheet --out DIR" ARGS --help)

sheet_tool_test(no_arguments RC 2 STDERR "--out is required")
sheet_tool_test(positional RC 2 STDERR "unexpected argument 'extra'" ARGS --out ${sheet_out}/x extra)
sheet_tool_test(dpi_inline_value RC 0 FILES ${sheet_out}/inline ARGS --out=${sheet_out}/inline
                --dpi=40)
sheet_tool_test(unknown_flag RC 2 STDERR "unknown option --colour" ARGS --out ${sheet_out}/x
                --colour red)
sheet_tool_test(missing_value RC 2 STDERR "--dpi needs a value" ARGS --out ${sheet_out}/x --dpi)
sheet_tool_test(dpi_zero RC 2 STDERR "--dpi must be in" ARGS --out ${sheet_out}/x --dpi 0)
sheet_tool_test(dpi_negative RC 2 STDERR "--dpi must be in" ARGS --out ${sheet_out}/x --dpi -5)
sheet_tool_test(dpi_too_high RC 2 STDERR "--dpi must be in" ARGS --out ${sheet_out}/x --dpi 2401)
sheet_tool_test(dpi_not_a_number RC 2 STDERR "--dpi expects a number" ARGS --out ${sheet_out}/x
                --dpi 300dpi)
sheet_tool_test(dpi_nan RC 2 STDERR "--dpi expects a number" ARGS --out ${sheet_out}/x --dpi nan)
sheet_tool_test(paper_malformed RC 2 STDERR "--paper expects" ARGS --out ${sheet_out}/x
                --paper a5)
sheet_tool_test(paper_malformed_size RC 2 STDERR "--paper expects" ARGS --out ${sheet_out}/x
                --paper 200x)
sheet_tool_test(grid_malformed RC 2 STDERR "--grid expects" ARGS --out ${sheet_out}/x --grid 5by6)
sheet_tool_test(grid_too_large RC 2 STDERR "at most 60 distinct markers" ARGS --out ${sheet_out}/x
                --grid 8x8)
sheet_tool_test(paper_too_small RC 2 STDERR "paper too small" ARGS --out ${sheet_out}/x
                --paper 20x20_mm)
sheet_tool_test(image_too_large RC 2 STDERR "outside 1..65535" ARGS --out ${sheet_out}/x
                --paper 10000x10000_mm --dpi 2400)
sheet_tool_test(unwritable_dir RC 1 STDERR "cannot create directories" ARGS --out
                /proc/papertrack_sheet_cannot_exist)
