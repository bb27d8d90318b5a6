# `vantage undistort`: undistorted images and PINHOLE model for dense MVS
# and splatting trainers, by COLMAP 3.8's rules and arithmetic.
add_library(vantage_undistort
  tent_resize.cc
  undistort_image.cc
  undistort_model.cc
  undistort_workspace.cc
  undistorted_camera.cc)
target_include_directories(vantage_undistort PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_undistort
  PUBLIC vantage_model vantage_base opencv_core
  PRIVATE vantage_io vantage_images vantage_sfm opencv_imgcodecs)
