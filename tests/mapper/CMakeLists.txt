vantage_add_test(mapper_tests
  SOURCES incremental_mapper_test.cc geometry_steps_test.cc
  LIBS vantage_mapper vantage_datasets)

# Runs the built `vantage` binary on the embedded sample.
vantage_add_test(reconstruct_cli_tests
  SOURCES reconstruct_cli_test.cc
  LIBS vantage_mapper vantage_datasets vantage_io)
target_compile_definitions(reconstruct_cli_tests PRIVATE
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(reconstruct_cli_tests vantage)
