# The shared data model (cameras, images, points, reconstruction). Every other
# library links it; it depends on nothing of ours.
add_library(vantage_model
  model/camera_model.cc
  model/reconstruction.cc)
target_include_directories(vantage_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_model PUBLIC Eigen3::Eigen Ceres::ceres)

# The feature and matching stages on the resumable workspace, with progress.
add_library(vantage_pipeline
  camera_prior.cc
  feature_stage.cc
  focal_check_stage.cc
  focal_self_calibration.cc
  image_diagnosis.cc
  matching_stage.cc
  pair_candidates.cc
  progress.cc)
target_include_directories(vantage_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_pipeline
  PUBLIC vantage_features vantage_io vantage_workspace vantage_model
         nlohmann_json::nlohmann_json
  PRIVATE Threads::Threads)

# The incremental mapper: tracks, initialisation, registration,
# triangulation, local and global bundle adjustment.
add_library(vantage_mapper
  absolute_pose.cc
  evaluation.cc
  incremental_mapper.cc
  mapper_input_loader.cc
  model_alignment.cc
  reconstruction_report.cc
  model_export.cc
  reconstruct_stage.cc
  staged_output_folder.cc
  model_builder.cc
  track_builder.cc
  triangulation.cc)
target_include_directories(vantage_mapper PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_mapper
  PUBLIC vantage_ba vantage_features vantage_workspace vantage_pipeline
         vantage_io vantage_model nlohmann_json::nlohmann_json
  PRIVATE opencv_calib3d opencv_core)

# Undistorted workspaces (images and PINHOLE model) for dense MVS.
add_subdirectory(undistort)
