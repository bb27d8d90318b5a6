// `vantage bench-ba`: our bundle adjustment against Ceres' bundle_adjuster
// example, both run as child processes in the same benchmark run and
// measured the same way (wall time around the process, peak memory from
// wait4), on the same plain-text problems, with the same loss, threads,
// iteration limit and linear solver.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace vantage::bench {

struct BenchBaOptions {
  std::vector<std::string> problems;  // BAL files, plain text or .bz2
  std::vector<std::string> solvers = {"dense-schur", "sparse-schur",
                                      "iterative-schur", "sparse-cholesky"};
  // Ceres' Schur solvers whose fastest every solver of ours is compared
  // with (wall/best); all three unless told (dense is hopeless at 1,000
  // cameras).
  std::vector<std::string> best_of = {"dense-schur", "sparse-schur",
                                      "iterative-schur"};
  std::string loss = "huber";      // passed to ours; the reference: huber, none
  int threads = 2;                 // both sides
  int max_iterations = 50;         // both sides
  int repeat = 1;                  // runs per measurement; the median is shown
  std::string csv_path;            // if set, the rows as CSV
  std::string plot_path;           // if set, a PNG of cost against time
  std::string vantage_executable;  // runs `ba` for our side
  std::string work_dir;  // build folder: reference/, bench-cache/, bench-runs/
  std::string ceres_examples_dir;  // sources of the reference
  std::string plot_script;         // tools/plot_cost_time.py
  std::string python = "/usr/bin/python3";

  // Empty if valid, else what is wrong.
  std::string Check() const;
};

struct BenchBaOutcome {
  int our_runs = 0;
  int our_failures = 0;  // rows of ours without numbers
  bool csv_failed = false;
};

// Prints the table to `out` and progress and notes to `log`. Throws
// InputError for invalid options or an unreadable problem.
BenchBaOutcome RunBenchBa(const BenchBaOptions& options, std::ostream& out,
                          std::ostream& log);

}  // namespace vantage::bench
