# Bundle adjustment: analytic reprojection costs, the Ceres problem, the
# solver choice, covariance.
add_library(vantage_ba
  bundle_adjustment.cc
  bundle_adjustment_options.cc
  reprojection_cost.cc
  pose_covariance.cc
  ba_problem.cc
  reprojection_cache.cc
  lm_solver_options.cc)
target_include_directories(vantage_ba PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_ba PUBLIC vantage_model Ceres::ceres)
