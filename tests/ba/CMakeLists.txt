# The suites mirror ba/'s rooms: problem/, native/, ceres/, and the front
# (the API, the dispatch, the diagnosis) here.
vantage_add_test(ba_tests
  SOURCES problem/reprojection_cost_test.cc problem/pose_covariance_test.cc
          problem/sparse_pose_covariance_test.cc
          native/native_solver_test.cc native/dense_cholesky_test.cc
          native/reference_step_test.cc native/schur_kernels_test.cc
          ceres/trilateration_test.cc
          bundle_adjustment_test.cc ba_diagnosis_test.cc point_prior_test.cc
  LIBS vantage_ba vantage_datasets)
