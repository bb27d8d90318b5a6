# Features: SIFT extraction (OpenCV), descriptor matching and two-view
# verification. Plain data in feature_types.h; OpenCV stays inside.
add_library(vantage_features
  sift_extractor.cc
  parallel_extraction.cc
  image_usability.cc
  feature_types.cc
  matcher.cc
  gemm_matcher.cc
  avx2_dot_kernel.cc
  flann_matcher.cc
  pair_selection.cc
  visual_vocabulary.cc
  global_descriptor.cc
  image_retrieval.cc
  metadata_neighbours.cc
  relative_pose_refinement.cc
  essential_pose.cc
  usac_params.cc
  chance_inliers.cc
  two_view_verification.cc)
target_include_directories(vantage_features PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_features
  PUBLIC vantage_model vantage_io opencv_core
  PRIVATE opencv_features2d opencv_imgproc opencv_flann opencv_calib3d
          Threads::Threads)
