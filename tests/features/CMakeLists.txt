vantage_add_test(features_tests
  SOURCES
    extraction_test.cc
    parallel_extraction_test.cc
    matching_test.cc
    avx2_dot_kernel_test.cc
    verification_test.cc
    matching_benchmark_test.cc
    strecha_data.cc
    synthetic_two_view.cc
  LIBS vantage_features vantage_io opencv_imgcodecs opencv_imgproc)
