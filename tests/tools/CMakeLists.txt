# tools/bench: the benchmark's parsers (no solver runs, no datasets needed).
vantage_add_test(tools_tests
  SOURCES bench/ceres_report_parser_test.cc
  LIBS vantage_bench)

# tools/cli: the built `vantage` binary end to end on the embedded sample,
# folders of photos and two unrelated scenes.
vantage_add_test(reconstruct_cli_tests
  SOURCES cli/reconstruct_cli_test.cc cli/two_scenes_cli_test.cc
    cli/internet_photos_cli_test.cc cli/bench_commands_cli_test.cc
    cli/shards_cli_test.cc cli/slurm_cli_test.cc
          cli/folder_cli_test.cc
  LIBS vantage_datasets vantage_io nlohmann_json::nlohmann_json
    PkgConfig::EXIV2 opencv_imgcodecs opencv_imgproc SQLite::SQLite3)
target_compile_definitions(reconstruct_cli_tests PRIVATE
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(reconstruct_cli_tests vantage)

# `vantage export-colmap-db` / `import-colmap-db` on the embedded sample:
# COLMAP 3.8's mapper on our export (the sample_radial_model fixture's
# workspace), our mapper on COLMAP's own database; skipped without colmap.
add_executable(colmap_database_cli_tests cli/colmap_database_cli_test.cc)
target_link_libraries(colmap_database_cli_tests PRIVATE vantage_workspace
  vantage_datasets vantage_io nlohmann_json::nlohmann_json SQLite::SQLite3
  GTest::gtest GTest::gtest_main)
target_compile_definitions(colmap_database_cli_tests PRIVATE
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VANTAGE_SAMPLE_MODEL="${VANTAGE_SAMPLE_MODEL}"
  VANTAGE_BINARY="$<TARGET_FILE:vantage>")
add_dependencies(colmap_database_cli_tests vantage)
gtest_discover_tests(colmap_database_cli_tests DISCOVERY_TIMEOUT 60
  PROPERTIES FIXTURES_REQUIRED sample_radial_model
  # One process at a time on the fixture's workspace (its lock).
  RESOURCE_LOCK sample_radial_workspace)

# `vantage reconstruct VIDEO` end to end on synthetic videos written by
# OpenCV's FFmpeg writer (skipped if it cannot write them), and files that
# are no video.
vantage_add_test(video_cli_tests
  SOURCES cli/video_cli_test.cc ../support/synthetic_video.cc
  LIBS Eigen3::Eigen nlohmann_json::nlohmann_json opencv_imgproc
       opencv_videoio)
target_include_directories(video_cli_tests PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(video_cli_tests vantage)

# `--masks` through the binary: the mask errors, the report, a changed mask
# re-extracting, shards with and without masks refused by merge.
vantage_add_test(masks_cli_tests
  SOURCES cli/masks_cli_test.cc ../support/synthetic_video.cc
  LIBS Eigen3::Eigen nlohmann_json::nlohmann_json opencv_imgcodecs
       opencv_imgproc opencv_videoio)
target_include_directories(masks_cli_tests PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(masks_cli_tests vantage)

# Full-size reconstructions of ../shared/datasets (a minute or two each):
# labelled "slow" so `ctest -LE slow` can leave them out, but run by
# default; one at a time, as each takes both cores and ~3 GB.
# The phone video (cli/video_full_size_test.cc) is compared with every third
# frame of it, extracted through OpenCV's FFmpeg backend.
add_executable(full_size_tests cli/full_size_test.cc
  cli/video_full_size_test.cc)
target_link_libraries(full_size_tests PRIVATE nlohmann_json::nlohmann_json
  opencv_videoio opencv_imgcodecs GTest::gtest GTest::gtest_main)
target_include_directories(full_size_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(full_size_tests PRIVATE
  VANTAGE_SHARED_DATASETS="${VANTAGE_SHARED_DATASETS}"
  VANTAGE_BINARY="$<TARGET_FILE:vantage>")
add_dependencies(full_size_tests vantage)
gtest_discover_tests(full_size_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS slow TIMEOUT ${VANTAGE_SLOW_TEST_TIMEOUT}
  RESOURCE_LOCK full_size_reconstruction)

# tools/inspect: statistics, comparison, and the built `vantage inspect`.
vantage_add_test(inspect_tests
  SOURCES inspect/cloud_statistics_test.cc
          inspect/reconstruction_statistics_test.cc
          inspect/cloud_comparison_test.cc
  LIBS vantage_inspect vantage_datasets)

# COLMAP's exported PLY (tests/data/inspect) against ours; assimp as an
# independent reader.
vantage_add_test(inspect_ply_tests
  SOURCES inspect/colmap_ply_test.cc
  LIBS vantage_io assimp::assimp)
target_compile_definitions(inspect_ply_tests PRIVATE
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Runs the built `vantage inspect` binary.
vantage_add_test(inspect_cli_tests
  SOURCES inspect/inspect_cli_test.cc
  LIBS vantage_io vantage_datasets nlohmann_json::nlohmann_json)
target_compile_definitions(inspect_cli_tests PRIVATE
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(inspect_cli_tests vantage)

# tools/render: PNG renders, histograms and the HTML viewer (opened in
# headless Chromium through playwright-core when chromium is installed).
set(VANTAGE_VIEWER_CHECK ${CMAKE_CURRENT_SOURCE_DIR}/render/viewer_check.js)
vantage_add_test(render_tests
  SOURCES render/scene_render_test.cc render/surface_fill_test.cc
          render/histogram_plot_test.cc render/html_viewer_test.cc
          render/viewer_framing.cc
  LIBS vantage_render vantage_datasets vantage_io opencv_imgcodecs
       opencv_imgproc)
target_compile_definitions(render_tests PRIVATE
  VANTAGE_NODE="${VANTAGE_NODE}"
  VANTAGE_VIEWER_BUILD="${CMAKE_BINARY_DIR}/viewer"
  VANTAGE_VIEWER_CHECK="${VANTAGE_VIEWER_CHECK}")

# The viewer on the embedded sample's model (the sample_radial_model
# fixture of tests/CMakeLists.txt reconstructs it first).
add_executable(viewer_sample_tests render/viewer_sample_test.cc
  render/viewer_framing.cc)
target_link_libraries(viewer_sample_tests PRIVATE vantage_render vantage_io
  opencv_imgcodecs nlohmann_json::nlohmann_json GTest::gtest
  GTest::gtest_main)
target_compile_definitions(viewer_sample_tests PRIVATE
  VANTAGE_SAMPLE_MODEL="${VANTAGE_SAMPLE_MODEL}"
  VANTAGE_NODE="${VANTAGE_NODE}"
  VANTAGE_VIEWER_BUILD="${CMAKE_BINARY_DIR}/viewer"
  VANTAGE_VIEWER_CHECK="${VANTAGE_VIEWER_CHECK}")
gtest_discover_tests(viewer_sample_tests DISCOVERY_TIMEOUT 60
  PROPERTIES FIXTURES_REQUIRED sample_radial_model)

# The Python module's place under the install prefix, when it is built
# (tools/python): both install tests expect it there.
set(vantage_installed_module)
if(TARGET vantage_python)
  set(vantage_installed_module
      ${VANTAGE_PYTHON_INSTALL_DIR}/$<TARGET_FILE_NAME:vantage_python>)
endif()

# `cmake --install` into a temporary prefix; the installed vantage
# reconstructs the embedded sample with the source and build trees hidden.
add_test(NAME install_prefix_reconstructs_the_sample
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh
          ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${vantage_installed_module})
set_tests_properties(install_prefix_reconstructs_the_sample PROPERTIES
  TIMEOUT ${VANTAGE_SLOW_TEST_TIMEOUT})

# The .deb that `cpack` makes from the same install rules.
add_test(NAME deb_package_holds_the_installed_programs
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/deb_test.sh ${CMAKE_BINARY_DIR}
          ${vantage_installed_module})
set_tests_properties(deb_package_holds_the_installed_programs PROPERTIES
  TIMEOUT 300)
