# `vantage inspect`'s library: loading a cloud or a reconstruction folder,
# cloud statistics through a nanoflann k-d tree, reconstruction statistics,
# cloud-to-cloud comparison, the JSON and text reports.
find_package(nanoflann REQUIRED)
add_library(vantage_inspect
  cloud_comparison.cc
  cloud_statistics.cc
  histogram_builder.cc
  inspect_input.cc
  inspect_json.cc
  inspect_report.cc
  inspect_text.cc
  neighbour_search.cc
  reconstruction_statistics.cc)
target_include_directories(vantage_inspect PUBLIC ${PROJECT_SOURCE_DIR})
# vantage_datasets for EvaluatePoses (the camera alignment of --compare).
target_link_libraries(vantage_inspect
  PUBLIC vantage_io vantage_model vantage_base nlohmann_json::nlohmann_json
  PRIVATE vantage_datasets vantage_render nanoflann::nanoflann)

# tools/bench-inspect's input: a synthetic coloured cloud of N points.
add_executable(vantage_synth_cloud synth_cloud.cc)
target_link_libraries(vantage_synth_cloud PRIVATE vantage_io vantage_base
  CLI11::CLI11)
