# The feature and matching stages; the resume and bad-image tests run the
# `vantage` binary as a child process, so it is built first.
vantage_add_test(pipeline_tests
  SOURCES camera_prior_test.cc feature_stage_test.cc matching_stage_test.cc
          focal_self_calibration_test.cc pair_candidates_test.cc
          ../features/synthetic_views.cc
          pipeline_test_util.cc progress_test.cc hardening_cli_test.cc
          degenerate_folders_test.cc
  LIBS vantage_pipeline vantage_workspace vantage_datasets SQLite::SQLite3
       opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
add_dependencies(pipeline_tests vantage)
target_compile_definitions(pipeline_tests PRIVATE
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# vantage undistort (pipeline/undistort/).
add_subdirectory(undistort)
