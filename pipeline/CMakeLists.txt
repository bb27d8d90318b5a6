# The shared data model (cameras, images, points, reconstruction). Every other
# library links it; it depends on nothing of ours.
add_library(vantage_model
  model/camera_model.cc
  model/reconstruction.cc)
target_include_directories(vantage_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_model PUBLIC Eigen3::Eigen Ceres::ceres)
