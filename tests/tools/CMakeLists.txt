# tools/: the benchmark's parsers (no solver runs, no datasets needed).
vantage_add_test(tools_tests
  SOURCES ceres_report_parser_test.cc
  LIBS vantage_bench)
