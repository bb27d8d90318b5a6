# Bundle adjustment, in rooms that include only downwards:
#   problem/  what is adjusted: options, summary, the layout, the
#             reprojection costs and rotation Jacobian, the covariance both
#             backends share (includes nothing else of ba/);
#   native/   our Levenberg-Marquardt with explicit Schur elimination and
#             its reduced camera solvers (includes problem/);
#   ceres/    the Ceres reference backend, its residual cache and its pose
#             covariance (includes problem/);
#   ba/       the API (bundle_adjustment.h), the dispatch between the
#             backends and the diagnosis (includes all three).
find_library(VANTAGE_CHOLMOD_LIBRARY cholmod REQUIRED)
find_path(VANTAGE_CHOLMOD_INCLUDE cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
add_library(vantage_ba
  bundle_adjustment.cc
  points_adjustment.cc
  ba_diagnosis.cc
  problem/bundle_adjustment_options.cc
  problem/ba_layout.cc
  problem/reprojection_cost.cc
  problem/pose_covariance.cc
  problem/schur_of_points.cc
  problem/gauge_null_space.cc
  problem/selected_inversion.cc
  problem/pose_block_inverse.cc
  native/thread_pool.cc
  native/robust_loss.cc
  native/native_problem.cc
  native/schur_pattern.cc
  native/schur_schedule.cc
  native/schur_former.cc
  native/schur_system.cc
  native/schur_product.cc
  native/schur_kernels.cc
  native/dense_cholesky.cc
  native/dense_reduced_solver.cc
  native/sparse_reduced_solver.cc
  native/iterative_reduced_solver.cc
  native/lm_minimizer.cc
  native/native_covariance.cc
  native/reference_step.cc
  native/native_bundle_adjustment.cc
  native/point_refinement.cc
  ceres/ceres_problem.cc
  ceres/reprojection_cache.cc
  ceres/lm_solver_options.cc
  ceres/ceres_pose_covariance.cc
  ceres/ceres_bundle_adjustment.cc)
target_include_directories(vantage_ba PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(vantage_ba PRIVATE ${VANTAGE_CHOLMOD_INCLUDE})
target_link_libraries(vantage_ba PUBLIC vantage_model vantage_base Ceres::ceres
  PRIVATE ${VANTAGE_CHOLMOD_LIBRARY} Threads::Threads)
