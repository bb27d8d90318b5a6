// What one benchmark run measured, for our `vantage ba` and for Ceres'
// bundle_adjuster alike. Numbers a side does not report are NaN.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace vantage::bench {

inline constexpr double kNotAvailable =
    std::numeric_limits<double>::quiet_NaN();

struct SolverRun {
  bool ok = false;     // the run finished and its report was read
  std::string error;   // if !ok: why, in one line
  int iterations = 0;  // minimizer iterations after the initial evaluation
  double initial_cost = kNotAvailable;  // Ceres' cost (half sum of squares)
  double final_cost = kNotAvailable;
  double final_rms_px = kNotAvailable;   // the reference does not print it
  double solve_seconds = kNotAvailable;  // solver-reported Solve() total
  double jacobian_seconds = kNotAvailable;
  double linear_solver_seconds = kNotAvailable;
  double wall_seconds = kNotAvailable;  // the whole child process
  int64_t peak_rss_bytes = 0;           // wait4() ru_maxrss of the child
  std::string termination;              // e.g. CONVERGENCE, NO_CONVERGENCE
  std::string linear_solver;            // as the solver reports it
  // (seconds since the solve began, cost after that iteration).
  std::vector<std::pair<double, double>> cost_trace;
};

// A failed run carrying `why`.
inline SolverRun FailedRun(const std::string& why) {
  SolverRun run;
  run.error = why;
  return run;
}

}  // namespace vantage::bench
