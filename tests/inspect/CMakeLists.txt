vantage_add_test(inspect_tests
  SOURCES cloud_statistics_test.cc reconstruction_statistics_test.cc
          cloud_comparison_test.cc
  LIBS vantage_inspect vantage_datasets)

# COLMAP's exported PLY (tests/data/inspect) against ours; assimp as an
# independent reader.
vantage_add_test(inspect_ply_tests
  SOURCES colmap_ply_test.cc
  LIBS vantage_io assimp::assimp)
target_compile_definitions(inspect_ply_tests PRIVATE
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Runs the built `vantage inspect` binary.
vantage_add_test(inspect_cli_tests
  SOURCES inspect_cli_test.cc
  LIBS vantage_io vantage_datasets nlohmann_json::nlohmann_json)
target_compile_definitions(inspect_cli_tests PRIVATE
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(inspect_cli_tests vantage)
