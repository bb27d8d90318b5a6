find_package(GTest REQUIRED)
include(GoogleTest)

# The suites `tools/test --sanitize-fast` (and so CI, after the plain run)
# builds and runs under ASan and UBSan, labelled sanitize-fast: the parsers
# of outside data, the workspace and its lock, the data model, the shared
# parallel loops and the replayed fuzz corpora (tests/fuzz). Seconds to
# run; what costs is the build, so the list stays with the libraries that
# parse and store.
set(VANTAGE_SANITIZE_FAST_TESTS base_tests model_tests io_tests workspace_tests
    image_reader_tests colmap_model_tests datasets_tests ground_truth_tests)

# The time limit of a test that reconstructs for minutes (the full-size
# sets, the install test): 600 s, well above the ~75 s they take here;
# under ASan and UBSan, whose instrumented code runs several times slower
# (a full-size reconstruction ran out of 600 s there), an hour.
if(VANTAGE_SANITIZE OR VANTAGE_FUZZ)
  set(VANTAGE_SLOW_TEST_TIMEOUT 3600)
else()
  set(VANTAGE_SLOW_TEST_TIMEOUT 600)
endif()

# vantage_add_test(NAME SOURCES... LIBS ...): one gtest binary under ctest.
function(vantage_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    VANTAGE_SHARED_DATASETS="${VANTAGE_SHARED_DATASETS}"
    VANTAGE_BINARY="$<TARGET_FILE:vantage>")
  if(name IN_LIST VANTAGE_SANITIZE_FAST_TESTS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
      PROPERTIES LABELS sanitize-fast)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# The layering README "Architecture" writes down, checked against every
# #include line and CMake target (seconds; no build needed).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layering
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check-layering
          --root ${PROJECT_SOURCE_DIR})

# The embedded sample reconstructed once, RADIAL with every intrinsic
# refined, for the tests that need a real model (the viewer's framing,
# `vantage undistort`): a ctest fixture, ~40 s of CPU. Re-runs reuse its
# workspace (features and matches).
set(VANTAGE_SAMPLE_MODEL ${CMAKE_BINARY_DIR}/test-fixtures/sample-radial)
add_test(NAME sample_radial_model
  COMMAND vantage reconstruct
    ${PROJECT_SOURCE_DIR}/datasets/sample/fountain-P11/images
    -o ${VANTAGE_SAMPLE_MODEL} --camera-model RADIAL
    --refine-intrinsics all --overwrite --quiet)
set_tests_properties(sample_radial_model PROPERTIES
  FIXTURES_SETUP sample_radial_model TIMEOUT ${VANTAGE_SLOW_TEST_TIMEOUT})

# One folder of tests per folder of code (tests/io/ply tests io/ply, ...);
# tests/support holds the helpers several of them share.
add_subdirectory(pipeline)
add_subdirectory(io)
add_subdirectory(datasets)
add_subdirectory(features)
add_subdirectory(ba)
add_subdirectory(tools)
add_subdirectory(fuzz)
add_subdirectory(python)

# Everything the sanitize-fast label needs built, and nothing more.
get_property(vantage_fuzz_replays GLOBAL PROPERTY VANTAGE_SANITIZE_FAST_FUZZERS)
add_custom_target(sanitize-fast-tests
  DEPENDS ${VANTAGE_SANITIZE_FAST_TESTS} ${vantage_fuzz_replays})
