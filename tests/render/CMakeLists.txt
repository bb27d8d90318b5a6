# Pictures: PNG renders, histograms and the HTML viewer (opened in headless
# Chromium through playwright-core when chromium is installed).
vantage_add_test(render_tests
  SOURCES scene_render_test.cc surface_fill_test.cc histogram_plot_test.cc
          html_viewer_test.cc viewer_framing.cc
  LIBS vantage_render vantage_datasets vantage_io opencv_imgcodecs
       opencv_imgproc)
target_compile_definitions(render_tests PRIVATE
  VANTAGE_NODE="${VANTAGE_NODE}"
  VANTAGE_VIEWER_BUILD="${CMAKE_BINARY_DIR}/viewer"
  VANTAGE_VIEWER_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/viewer_check.js")

# The viewer on the embedded sample's model (the sample_radial_model
# fixture of tests/CMakeLists.txt reconstructs it first).
add_executable(viewer_sample_tests viewer_sample_test.cc viewer_framing.cc)
target_link_libraries(viewer_sample_tests PRIVATE vantage_render vantage_io
  opencv_imgcodecs nlohmann_json::nlohmann_json GTest::gtest
  GTest::gtest_main)
target_compile_definitions(viewer_sample_tests PRIVATE
  VANTAGE_SAMPLE_MODEL="${VANTAGE_SAMPLE_MODEL}"
  VANTAGE_NODE="${VANTAGE_NODE}"
  VANTAGE_VIEWER_BUILD="${CMAKE_BINARY_DIR}/viewer"
  VANTAGE_VIEWER_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/viewer_check.js")
gtest_discover_tests(viewer_sample_tests DISCOVERY_TIMEOUT 60
  PROPERTIES FIXTURES_REQUIRED sample_radial_model)
