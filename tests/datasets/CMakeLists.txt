# Synthetic scenes: determinism, exact truth, noise and outlier statistics.
vantage_add_test(datasets_tests SOURCES synthetic_scene_test.cc LIBS vantage_datasets)

# Ground-truth readers (Strecha, Middlebury) on the real sets and by hand,
# and the embedded sample against the set it was made from.
vantage_add_test(ground_truth_tests
  SOURCES ground_truth_test.cc sample_test.cc
  LIBS vantage_datasets opencv_imgcodecs opencv_imgproc)
target_compile_definitions(ground_truth_tests PRIVATE
  VANTAGE_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/datasets/sample")

# `vantage evaluate` end to end on a perturbed fountain-P11 model.
vantage_add_test(evaluate_tests
  SOURCES evaluate_test.cc
  LIBS vantage_io vantage_datasets nlohmann_json::nlohmann_json)
target_compile_definitions(evaluate_tests PRIVATE
  VANTAGE_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/datasets/sample")
add_dependencies(evaluate_tests vantage)
