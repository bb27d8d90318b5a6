# pipeline/base: progress lines, the parallel loops, the timer.
vantage_add_test(base_tests
  SOURCES base/progress_test.cc base/parallel_for_test.cc
  LIBS vantage_base)

# pipeline/model: the reconstruction's invariants.
vantage_add_test(model_tests SOURCES model/reconstruction_test.cc
  LIBS vantage_model)

# pipeline/global: rotation averaging, the triangle check, positioning.
vantage_add_test(global_tests
  SOURCES global/rotation_averaging_test.cc global/global_positioning_test.cc
    global/tree_positions_test.cc
  LIBS vantage_global)

# pipeline/sfm: the mapper's steps and the whole mapper on synthetic input.
vantage_add_test(mapper_tests
  SOURCES sfm/incremental_mapper_test.cc sfm/geometry_steps_test.cc
    sfm/initial_pair_test.cc sfm/mapper_completeness_test.cc
    sfm/global_mapper_test.cc sfm/pair_rotation_agreement_test.cc
    sfm/clustered_mapper_test.cc
  LIBS vantage_sfm vantage_datasets)

# pipeline/stages: the feature and matching stages; the resume and
# bad-image tests run the `vantage` binary as a child process, so it is
# built first.
vantage_add_test(pipeline_tests
  SOURCES stages/camera_prior_test.cc stages/feature_stage_test.cc
          stages/matching_stage_test.cc stages/focal_self_calibration_test.cc
          stages/pair_candidates_test.cc stages/pipeline_test_util.cc
          stages/hardening_cli_test.cc stages/degenerate_folders_test.cc
          stages/cluster_model_store_test.cc
          ../support/synthetic_views.cc
  LIBS vantage_stages vantage_workspace vantage_datasets SQLite::SQLite3
       opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json)
add_dependencies(pipeline_tests vantage)
target_compile_definitions(pipeline_tests PRIVATE
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# pipeline/undistort: vantage undistort.
add_subdirectory(undistort)

# pipeline/stages: a video's frames chosen into a workspace, on synthetic
# videos written by OpenCV's FFmpeg writer (skipped if it cannot write).
vantage_add_test(video_frames_tests
  SOURCES stages/video_frames_stage_test.cc ../support/synthetic_video.cc
  LIBS vantage_stages Eigen3::Eigen nlohmann_json::nlohmann_json
       opencv_imgcodecs opencv_imgproc opencv_videoio)

# pipeline/stages: --masks on a synthetic room with a card moving on its own
# (features under the mask, poses against the truth, the mask checks).
vantage_add_test(masks_tests
  SOURCES stages/image_masks_test.cc ../support/synthetic_video.cc
  LIBS vantage_stages vantage_datasets vantage_io Eigen3::Eigen
       opencv_imgcodecs opencv_imgproc opencv_videoio)
