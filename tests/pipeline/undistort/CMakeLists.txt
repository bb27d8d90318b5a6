# vantage undistort: the PINHOLE cameras (against COLMAP 3.8's choice), the
# warp against a synthetic truth, the resize filter, the moved features.
vantage_add_test(undistort_tests
  SOURCES undistorted_camera_test.cc tent_resize_test.cc
          undistort_image_test.cc undistort_model_test.cc
  LIBS vantage_undistort vantage_mapper vantage_datasets opencv_imgproc)
