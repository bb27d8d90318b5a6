# Pictures: PNG renders, histograms and the HTML viewer (opened in headless
# Chromium through playwright-core when chromium is installed).
vantage_add_test(render_tests
  SOURCES scene_render_test.cc surface_fill_test.cc histogram_plot_test.cc
          html_viewer_test.cc
  LIBS vantage_render vantage_datasets vantage_io opencv_imgcodecs
       opencv_imgproc)
target_compile_definitions(render_tests PRIVATE
  VANTAGE_NODE="${VANTAGE_NODE}"
  VANTAGE_VIEWER_BUILD="${CMAKE_BINARY_DIR}/viewer"
  VANTAGE_VIEWER_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/viewer_check.js")
