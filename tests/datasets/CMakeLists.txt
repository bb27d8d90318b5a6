# Synthetic scenes: determinism, exact truth, noise and outlier statistics.
vantage_add_test(datasets_tests SOURCES synthetic_scene_test.cc LIBS vantage_datasets)
