vantage_add_test(features_tests
  SOURCES
    extraction/extraction_test.cc
    extraction/parallel_extraction_test.cc
    extraction/masked_extraction_test.cc
    matching/matching_test.cc
    matching/avx2_dot_kernel_test.cc
    matching/matching_benchmark_test.cc
    geometry/verification_test.cc
    retrieval/retrieval_test.cc
    retrieval/inverted_file_test.cc
    retrieval/metadata_neighbours_test.cc
    ../support/synthetic_views.cc
    ../support/fountain_pairs.cc
    ../support/strecha_data.cc
    ../support/synthetic_two_view.cc
  LIBS vantage_features vantage_images opencv_imgcodecs opencv_imgproc)

# fountain-P11's verified pairs at the product's default extraction size
# (3200 px, 8192 features): ~1 min and ~3 GB, so labelled "slow" and run one
# at a time with the other full-size tests.
add_executable(features_full_size_tests
  geometry/full_size_verification_test.cc
  ../support/fountain_pairs.cc
  ../support/strecha_data.cc)
target_link_libraries(features_full_size_tests PRIVATE vantage_features
  vantage_images opencv_imgcodecs opencv_imgproc GTest::gtest
  GTest::gtest_main)
target_compile_definitions(features_full_size_tests PRIVATE
  VANTAGE_SHARED_DATASETS="${VANTAGE_SHARED_DATASETS}")
gtest_discover_tests(features_full_size_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS slow TIMEOUT ${VANTAGE_SLOW_TEST_TIMEOUT}
  RESOURCE_LOCK full_size_reconstruction)

# features/keyframes: the frame-selection rule on synthetic schedules, and
# the per-frame measurements on frames with known motion.
vantage_add_test(keyframes_tests
  SOURCES keyframes/keyframe_selection_test.cc keyframes/frame_motion_test.cc
          ../support/synthetic_video.cc
  LIBS vantage_keyframes Eigen3::Eigen opencv_imgproc opencv_videoio)
