# Features: SIFT extraction (extraction/, OpenCV), descriptor matching
# (matching/), two-view verification (geometry/) and the choice of pairs to
# match (retrieval/). Plain data in pipeline/model/feature_types.h; OpenCV
# stays inside.
add_library(vantage_features
  extraction/image_usability.cc
  extraction/parallel_extraction.cc
  extraction/sift_extractor.cc
  matching/avx2_dot_kernel.cc
  matching/flann_matcher.cc
  matching/gemm_matcher.cc
  matching/matcher.cc
  geometry/chance_inliers.cc
  geometry/essential_pose.cc
  geometry/relative_pose_refinement.cc
  geometry/two_view_verification.cc
  geometry/usac_params.cc
  retrieval/approximate_retrieval.cc
  retrieval/global_descriptor.cc
  retrieval/image_retrieval.cc
  retrieval/metadata_neighbours.cc
  retrieval/pair_selection.cc
  retrieval/visual_vocabulary.cc)
target_include_directories(vantage_features PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_features
  PUBLIC vantage_model vantage_images vantage_base opencv_core
  PRIVATE opencv_features2d opencv_imgproc opencv_flann opencv_calib3d faiss)

# Which frames of a video to keep (keyframes/): corners tracked between
# frames (OpenCV's video module), sharpness, and the selection rule as a
# pure function of those measurements.
add_library(vantage_keyframes
  keyframes/frame_motion.cc
  keyframes/keyframe_selection.cc)
target_include_directories(vantage_keyframes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_keyframes
  PUBLIC vantage_base opencv_core
  PRIVATE opencv_imgproc opencv_video)
