# pipeline/base: progress lines, the parallel loops, the timer, huge pages.
vantage_add_test(base_tests
  SOURCES base/progress_test.cc base/parallel_for_test.cc
    base/huge_pages_test.cc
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
    sfm/clustered_mapper_test.cc sfm/camera_plausibility_test.cc
  LIBS vantage_sfm vantage_datasets opencv_core)

# pipeline/stages: the feature and matching stages; the resume and
# bad-image tests run the `vantage` binary as a child process, so it is
# built first.
vantage_add_test(pipeline_tests
  SOURCES stages/camera_prior_test.cc stages/feature_stage_test.cc
          stages/matching_stage_test.cc stages/focal_self_calibration_test.cc
          stages/pair_candidates_test.cc stages/pipeline_test_util.cc
          stages/track_closure_pairs_test.cc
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
# pipeline/georeference: the PROJ frames, the robust similarity, GCPs and
# GPS on synthetic scenes with known truth, the files read back by a
# Python reader that knows nothing of Vantage; the CLI's refusals of what
# cannot work, before anything runs (the `vantage` binary, built first).
vantage_add_test(georeference_tests
  SOURCES georeference/geodetic_frame_test.cc
          georeference/robust_similarity_test.cc
          georeference/gcp_list_test.cc
          georeference/georeference_test.cc
          georeference/georeference_cli_test.cc
  LIBS vantage_georeference vantage_datasets vantage_io
       nlohmann_json::nlohmann_json)
add_dependencies(georeference_tests vantage)
target_compile_definitions(georeference_tests PRIVATE
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Lund's 29 phone photos georeferenced by their EXIF GPS, end to end:
# ~150 s the first time on the shared 2-core machine (features 36 s,
# matching 107 s), seconds once its workspace in test-fixtures/ holds the
# features and matches; labelled slow, one full-size run at a time.
add_executable(lund_gps_tests georeference/lund_gps_test.cc)
target_link_libraries(lund_gps_tests PRIVATE vantage_georeference
  vantage_images nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
add_dependencies(lund_gps_tests vantage)
gtest_discover_tests(lund_gps_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS slow TIMEOUT ${VANTAGE_SLOW_TEST_TIMEOUT}
  RESOURCE_LOCK full_size_reconstruction)
target_compile_definitions(lund_gps_tests PRIVATE
  VANTAGE_SHARED_DATASETS="${VANTAGE_SHARED_DATASETS}"
  VANTAGE_BINARY="$<TARGET_FILE:vantage>"
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VANTAGE_TEST_FIXTURES="${CMAKE_BINARY_DIR}/test-fixtures")

# The embedded sample georeferenced by ground control points placed in its
# ground truth's frame, end to end (the sample_radial_model fixture's
# workspace: only the mapper runs).
add_executable(sample_gcp_tests georeference/sample_gcp_test.cc)
target_link_libraries(sample_gcp_tests PRIVATE vantage_georeference
  vantage_datasets nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
add_dependencies(sample_gcp_tests vantage)
target_compile_definitions(sample_gcp_tests PRIVATE
  VANTAGE_SAMPLE_MODEL="${VANTAGE_SAMPLE_MODEL}"
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VANTAGE_BINARY="$<TARGET_FILE:vantage>")
gtest_discover_tests(sample_gcp_tests DISCOVERY_TIMEOUT 60
  PROPERTIES FIXTURES_REQUIRED sample_radial_model
  # One process at a time on the fixture's workspace (its lock).
  RESOURCE_LOCK sample_radial_workspace)
