# The bottom of the layering (README "Architecture") and the stages on top.

# What every layer shares: errors and exit codes, the timer, the parallel
# loops, progress lines, peak memory. Depends on nothing of ours.
add_library(vantage_base
  base/progress.cc)
target_include_directories(vantage_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_base PUBLIC Threads::Threads)

# The data model every stage shares: cameras, images, points, tracks, the
# reconstruction, feature types, ground-truth poses.
add_library(vantage_model
  model/camera_model.cc
  model/feature_types.cc
  model/reconstruction.cc)
target_include_directories(vantage_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_model PUBLIC Eigen3::Eigen
  Ceres::ceres)

# Global estimation on plain data: rotation averaging, global positioning
# of cameras and points, the cycle check of the view graph.
add_library(vantage_global
  global/cycle_check.cc
  global/global_positioning.cc
  global/positioning_solver.cc
  global/tree_positions.cc
  global/rotation_averaging.cc
  global/view_graph_partition.cc)
target_include_directories(vantage_global PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_global
  PUBLIC vantage_model vantage_base Eigen3::Eigen
  PRIVATE Ceres::ceres ${METIS_LIBRARY})
target_include_directories(vantage_global PRIVATE ${METIS_INCLUDE_DIR})

# The incremental mapper on plain data: tracks, initialisation, PnP
# registration, triangulation, local and global bundle adjustment, model
# merging, the model's report.
add_library(vantage_sfm
  sfm/absolute_pose.cc
  sfm/camera_plausibility.cc
  sfm/clustered_mapper.cc
  sfm/global_mapper.cc
  sfm/incremental_mapper.cc
  sfm/mapper_choice.cc
  sfm/model_alignment.cc
  sfm/model_builder.cc
  sfm/model_growth.cc
  sfm/relative_rotations.cc
  sfm/reconstruction_report.cc
  sfm/track_builder.cc
  sfm/triangulation.cc)
target_include_directories(vantage_sfm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_sfm
  PUBLIC vantage_ba vantage_global vantage_model vantage_base
         nlohmann_json::nlohmann_json
  PRIVATE opencv_calib3d opencv_core)

# Georeferencing a finished model: EXIF GPS or ground control points, the
# local east-north-up frame and the projected CRS through PROJ.
add_library(vantage_georeference
  georeference/gcp_georeference.cc
  georeference/gcp_list.cc
  georeference/geodetic_frame.cc
  georeference/georeference.cc
  georeference/georeference_outputs.cc
  georeference/robust_similarity.cc)
target_include_directories(vantage_georeference PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_georeference
  PUBLIC vantage_sfm vantage_ba vantage_model vantage_base
         nlohmann_json::nlohmann_json
  PRIVATE vantage_io PROJ::proj)

# The stages on the resumable workspace, with progress: features, matching
# (pair selection, verification, the focal check), the mapper's input,
# `vantage reconstruct` chaining them, the exported model folder, a video's
# frames chosen into the workspace, COLMAP databases in and out.
add_library(vantage_stages
  stages/camera_prior.cc
  stages/cluster_model_store.cc
  stages/colmap_database_export.cc
  stages/colmap_database_import.cc
  stages/cluster_task.cc
  stages/feature_stage.cc
  stages/focal_check_stage.cc
  stages/focal_self_calibration.cc
  stages/image_masks.cc
  stages/image_diagnosis.cc
  stages/mapper_input_loader.cc
  stages/matching_stage.cc
  stages/model_export.cc
  stages/pair_candidates.cc
  stages/track_closure_pairs.cc
  stages/reconstruct_stage.cc
  stages/shard_merge.cc
  stages/shard_spec.cc
  stages/video_frames.cc
  stages/video_frames_stage.cc)
target_include_directories(vantage_stages PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_stages
  PUBLIC vantage_sfm vantage_georeference vantage_features vantage_keyframes
         vantage_workspace
         vantage_images vantage_video vantage_io vantage_model vantage_base
         nlohmann_json::nlohmann_json)

# Undistorted workspaces (images and PINHOLE model) for dense MVS.
add_subdirectory(undistort)
