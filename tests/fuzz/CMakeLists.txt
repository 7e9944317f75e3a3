# Fuzz harnesses (docs/reliability.md): one per input a user or a network peer hands the programs.
#  - With PAPERTRACK_FUZZ (clang, libFuzzer): executables fuzz_<name>, target papertrack_fuzzers,
#    run by scripts/fuzz.sh (CI: a short bounded run of each over its corpus).
#  - Otherwise (gcc: the Release and sanitizer builds): replay_<name> feeds the committed corpus
#    tests/fuzz/corpus/<name>, every input that once broke a contract included, through the same
#    harness: a unit test.
# name=library,library,...
set(fuzz_harnesses
  image_detect=papertrack::vision,papertrack::vision_io
  camera_yaml=papertrack::geometry
  rig_folder=papertrack::geometry
  launch_plan=papertrack::process
  layout_json=papertrack::markers
  paper2d_cdr=papertrack::dds_paper2d,papertrack::dds_observations
  paper3d_cdr=papertrack::dds_paper3d
  robot_command_cdr=papertrack::dds_robot)

if(PAPERTRACK_FUZZ)
  add_custom_target(papertrack_fuzzers)
endif()
foreach(entry ${fuzz_harnesses})
  string(REPLACE "=" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 deps)
  string(REPLACE "," ";" deps "${deps}")
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  if(PAPERTRACK_FUZZ)
    add_executable(fuzz_${name} ${source})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(papertrack_fuzzers fuzz_${name})
    set(target fuzz_${name})
  else()
    add_executable(replay_${name} ${source} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
    add_dependencies(papertrack_unit_tests replay_${name})
    add_test(NAME fuzz_corpus.${name}
             COMMAND replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_corpus.${name} PROPERTIES LABELS unit)
    set(target replay_${name})
  endif()
  target_compile_options(${target} PRIVATE ${PAPERTRACK_WARNINGS})
  target_link_libraries(${target} PRIVATE ${deps})
endforeach()

# Writes the seed corpora of every harness (run once; the output is committed):
# `make_fuzz_seeds . tests/fuzz/corpus` from the repository folder.
if(NOT PAPERTRACK_FUZZ)
  add_executable(make_fuzz_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_fuzz_seeds.cpp)
  target_compile_options(make_fuzz_seeds PRIVATE ${PAPERTRACK_WARNINGS})
  target_link_libraries(make_fuzz_seeds PRIVATE papertrack_test_support)
endif()
