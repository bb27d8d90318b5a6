# Bundle adjustment: analytic reprojection costs, the problem layout, the
# native Levenberg-Marquardt with explicit Schur elimination (native/), the
# Ceres reference backend, the solver choice, covariance, diagnosis.
find_library(VANTAGE_CHOLMOD_LIBRARY cholmod REQUIRED)
find_path(VANTAGE_CHOLMOD_INCLUDE cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
add_library(vantage_ba
  bundle_adjustment.cc
  bundle_adjustment_options.cc
  reprojection_cost.cc
  pose_covariance.cc
  ba_layout.cc
  ba_problem.cc
  ba_diagnosis.cc
  reprojection_cache.cc
  lm_solver_options.cc
  native/thread_pool.cc
  native/robust_loss.cc
  native/native_problem.cc
  native/schur_system.cc
  native/schur_kernels.cc
  native/dense_cholesky.cc
  native/dense_reduced_solver.cc
  native/sparse_reduced_solver.cc
  native/iterative_reduced_solver.cc
  native/lm_minimizer.cc
  native/native_covariance.cc
  native/native_bundle_adjustment.cc)
target_include_directories(vantage_ba PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(vantage_ba PRIVATE ${VANTAGE_CHOLMOD_INCLUDE})
target_link_libraries(vantage_ba PUBLIC vantage_model vantage_base Ceres::ceres
  PRIVATE ${VANTAGE_CHOLMOD_LIBRARY} Threads::Threads)
