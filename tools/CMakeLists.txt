add_subdirectory(render)
add_subdirectory(inspect)
add_subdirectory(cluster)

# The `vantage` CLI: one thin file per subcommand. `vantage` itself is a
# launcher (cli/launcher_main.cc) that executes vantage-ba for `vantage ba`
# and vantage-full for everything else; building `vantage` builds all three.
# Every subcommand's options and callback, as a library so that the
# option-parsing fuzz harness (tests/fuzz) parses exactly what vantage-full
# parses.
add_library(vantage_cli STATIC
  cli/all_commands.cc
  cli/cli_main.cc
  cli/ba_command.cc
  cli/ba_report.cc
  cli/bench_ba_command.cc
  cli/synth_ba_command.cc
  cli/bench_mapper_command.cc
  cli/bench_retrieval_command.cc
  cli/features_command.cc
  cli/match_command.cc
  cli/merge_command.cc
  cli/status_command.cc
  cli/evaluate_command.cc
  cli/export_command.cc
  cli/export_colmap_db_command.cc
  cli/import_colmap_db_command.cc
  cli/inspect_command.cc
  cli/option_parsing.cc
  cli/pair_selection_options.cc
  cli/reconstruct_command.cc
  cli/undistort_command.cc)
target_include_directories(vantage_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_cli PUBLIC
  vantage_stages vantage_sfm vantage_ba vantage_datasets vantage_undistort
  vantage_features
  vantage_inspect vantage_render vantage_export vantage_bench vantage_cluster
  vantage_workspace vantage_io vantage_model vantage_base
  CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(vantage_cli PRIVATE
  VANTAGE_CERES_EXAMPLES="/usr/share/doc/ceres-solver-doc/examples"
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(vantage-full cli/full_main.cc)
target_link_libraries(vantage-full PRIVATE vantage_cli)
# `vantage ba` alone: no photo library (OpenCV, exiv2) is linked, and
# --as-needed drops the shared libraries that a linked target declares but
# `ba` never calls, so the process starts in a few milliseconds.
add_executable(vantage-ba
  cli/ba_main.cc
  cli/cli_main.cc
  cli/ba_command.cc
  cli/ba_report.cc)
target_link_libraries(vantage-ba PRIVATE vantage_ba vantage_io vantage_model
  vantage_base CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_options(vantage-ba PRIVATE -Wl,--as-needed)

add_executable(vantage cli/launcher_main.cc cli/huge_pages.cc)
target_include_directories(vantage PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(vantage vantage-full vantage-ba)

# `cmake --install build --prefix P`: the launcher and the two programs it
# runs side by side in P/bin (our libraries are static, so nothing else of
# ours is needed), and bench-ba's plot script in P/share/vantage. Tests,
# benchmarks and the sources stay behind.
install(TARGETS vantage vantage-full vantage-ba RUNTIME DESTINATION bin)
install(PROGRAMS plot_cost_time.py DESTINATION share/vantage)

# `vantage bench-ba`'s parts: child processes, the Ceres reference, reports.
add_library(vantage_bench
  bench/bench_ba.cc
  bench/bench_row.cc
  bench/bench_runner.cc
  bench/bench_table.cc
  bench/ceres_report_parser.cc
  bench/child_process.cc
  bench/cost_plot.cc
  bench/our_solver.cc
  bench/plain_text_cache.cc
  bench/reference_solver.cc)
target_include_directories(vantage_bench PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_bench
  PUBLIC nlohmann_json::nlohmann_json PRIVATE vantage_base BZip2::BZip2)

# tools/make-sample's helper: the downscaled fountain-P11 in datasets/sample.
add_executable(vantage_make_sample make_sample.cc)
target_link_libraries(vantage_make_sample PRIVATE vantage_datasets
  vantage_base CLI11::CLI11 opencv_core opencv_imgcodecs opencv_imgproc)

# `import vantage` (pybind11): the same calls as the CLI, from Python.
add_subdirectory(python)
