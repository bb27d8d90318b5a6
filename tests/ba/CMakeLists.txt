vantage_add_test(ba_tests
  SOURCES reprojection_cost_test.cc trilateration_test.cc
          bundle_adjustment_test.cc pose_covariance_test.cc
          native_solver_test.cc ba_diagnosis_test.cc
  LIBS vantage_ba vantage_datasets)
