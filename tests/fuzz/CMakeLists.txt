# One harness per parser of outside data (README: Hardening). With
# VANTAGE_FUZZ (clang) each is a libFuzzer binary that tools/fuzz runs;
# otherwise each is linked with replay_main.cc, and ctest replays its
# committed corpus, corpus/NAME, every input found by fuzzing included, so
# a fixed crash stays fixed in every build.
set(VANTAGE_FUZZ_CORPORA ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

# vantage_add_fuzzer(NAME [SLOW_BUILD] LIBS...): harness NAME_fuzzer.cc as
# fuzz_NAME. Its corpus replay is in the sanitize-fast set unless
# SLOW_BUILD (the harness links every library, too long to build twice in
# CI).
function(vantage_add_fuzzer name)
  cmake_parse_arguments(F "SLOW_BUILD" "" "" ${ARGN})
  if(VANTAGE_FUZZ)
    add_executable(fuzz_${name} ${name}_fuzzer.cc)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set(replay_args -runs=0)
  else()
    add_executable(fuzz_${name} ${name}_fuzzer.cc replay_main.cc)
    set(replay_args)
  endif()
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${F_UNPARSED_ARGUMENTS})
  add_test(NAME fuzz_corpus_${name}
           COMMAND fuzz_${name} ${replay_args} ${VANTAGE_FUZZ_CORPORA}/${name})
  set_property(GLOBAL APPEND PROPERTY VANTAGE_FUZZERS fuzz_${name})
  if(F_SLOW_BUILD)
    set_tests_properties(fuzz_corpus_${name} PROPERTIES LABELS fuzz-corpus)
  else()
    set_tests_properties(fuzz_corpus_${name} PROPERTIES
      LABELS "fuzz-corpus;sanitize-fast")
    set_property(GLOBAL APPEND PROPERTY VANTAGE_SANITIZE_FAST_FUZZERS
      fuzz_${name})
  endif()
endfunction()

vantage_add_fuzzer(bal vantage_io)
vantage_add_fuzzer(ply vantage_io)
vantage_add_fuzzer(colmap_text vantage_io)
vantage_add_fuzzer(strecha_camera vantage_datasets)
vantage_add_fuzzer(middlebury_par vantage_datasets)
vantage_add_fuzzer(image_file vantage_images)
vantage_add_fuzzer(workspace vantage_workspace)
vantage_add_fuzzer(colmap_database vantage_workspace)
vantage_add_fuzzer(cli_options SLOW_BUILD vantage_cli)

get_property(fuzzers GLOBAL PROPERTY VANTAGE_FUZZERS)
add_custom_target(fuzzers DEPENDS ${fuzzers})
