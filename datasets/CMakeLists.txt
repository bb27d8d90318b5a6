# Dataset readers (Strecha, Middlebury ground truth), the evaluation of a
# model against ground truth, and synthetic scenes with known truth.
add_library(vantage_datasets
  evaluation.cc
  ground_truth.cc
  synthetic_mapper_input.cc
  synthetic_scene.cc
  text_tokens.cc)
target_include_directories(vantage_datasets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_datasets PUBLIC vantage_model vantage_base)
