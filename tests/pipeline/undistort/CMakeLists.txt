# vantage undistort: the PINHOLE cameras (against COLMAP 3.8's choice), the
# warp against a synthetic truth and exact sums, the resize filter (against
# FreeImage itself when installed), the moved features.
vantage_add_test(undistort_tests
  SOURCES undistorted_camera_test.cc tent_resize_test.cc
          undistort_image_test.cc undistort_model_test.cc
  LIBS vantage_undistort vantage_sfm vantage_io vantage_datasets opencv_imgproc
       ${CMAKE_DL_LIBS})

# Runs the built `vantage undistort` (and COLMAP's image_undistorter, when
# installed, as the reference) on a small synthetic workspace.
vantage_add_test(undistort_cli_tests
  SOURCES undistort_cli_test.cc colmap_runner.cc
  LIBS vantage_io vantage_datasets opencv_imgcodecs opencv_imgproc)
add_dependencies(undistort_cli_tests vantage)

# The same on the embedded sample's model (the sample_radial_model fixture
# of tests/CMakeLists.txt reconstructs it first).
add_executable(undistort_sample_tests undistort_sample_test.cc
  colmap_runner.cc)
target_link_libraries(undistort_sample_tests PRIVATE vantage_io
  vantage_sfm opencv_imgcodecs GTest::gtest GTest::gtest_main)
target_compile_definitions(undistort_sample_tests PRIVATE
  VANTAGE_SAMPLE_MODEL="${VANTAGE_SAMPLE_MODEL}"
  VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VANTAGE_BINARY="$<TARGET_FILE:vantage>")
add_dependencies(undistort_sample_tests vantage)
gtest_discover_tests(undistort_sample_tests DISCOVERY_TIMEOUT 60
  PROPERTIES FIXTURES_REQUIRED sample_radial_model)
