vantage_add_test(mapper_tests
  SOURCES incremental_mapper_test.cc geometry_steps_test.cc
    initial_pair_test.cc mapper_completeness_test.cc
  LIBS vantage_mapper vantage_datasets)

# Runs the built `vantage` binary on the embedded sample.
vantage_add_test(reconstruct_cli_tests
  SOURCES reconstruct_cli_test.cc two_scenes_cli_test.cc folder_cli_test.cc
  LIBS vantage_mapper vantage_datasets vantage_io nlohmann_json::nlohmann_json
    PkgConfig::EXIV2)
target_compile_definitions(reconstruct_cli_tests PRIVATE
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(reconstruct_cli_tests vantage)

# Full-size reconstructions of ../shared/datasets (a minute or two each):
# labelled "slow" so `ctest -LE slow` can leave them out, but run by
# default; one at a time, as each takes both cores and ~3 GB.
add_executable(full_size_tests full_size_test.cc)
target_link_libraries(full_size_tests PRIVATE nlohmann_json::nlohmann_json
  GTest::gtest GTest::gtest_main)
target_include_directories(full_size_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(full_size_tests PRIVATE
  VANTAGE_SHARED_DATASETS="${VANTAGE_SHARED_DATASETS}"
  VANTAGE_BINARY="$<TARGET_FILE:vantage>")
add_dependencies(full_size_tests vantage)
gtest_discover_tests(full_size_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS slow TIMEOUT 600 RESOURCE_LOCK full_size_reconstruction)
