// Reads what Ceres' bundle_adjuster example prints: the per-iteration table
// of minimizer_progress_to_stdout and Solver::Summary::FullReport() (Ceres
// 2.1, trust-region minimizer).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace vantage::bench {

// One line of the table: "iter cost cost_change |gradient| |step| tr_ratio
// tr_radius ls_iter iter_time total_time". Iteration 0 is the evaluation at
// the starting point. For a rejected step Ceres prints the rejected
// candidate's cost.
struct CeresIteration {
  int iteration = 0;
  double cost = 0;
  double cost_change = 0;  // accepted cost before the step minus `cost`
  double gradient_norm = 0;
  double step_norm = 0;
  double tr_ratio = 0;  // actual over predicted decrease
  double tr_radius = 0;
  int linear_solver_iterations = 0;
  double iteration_seconds = 0;
  double total_seconds = 0;  // since Solve() began, preprocessor included
};

struct CeresReport {
  // Minimizer iterations after iteration 0: successful plus unsuccessful
  // steps minus one (FullReport counts iteration 0 as a successful step).
  int iterations = 0;
  int successful_steps = 0;  // as printed, iteration 0 included
  int unsuccessful_steps = 0;
  double initial_cost = 0;
  double final_cost = 0;            // of the best (last accepted) point
  double preprocessor_seconds = 0;  // Time section of FullReport
  double residual_seconds = 0;      // "Residual only evaluation"
  double jacobian_seconds = 0;      // "Jacobian & residual evaluation"
  double linear_solver_seconds = 0;
  double minimizer_seconds = 0;
  double total_seconds = 0;           // "Total": all of Solve()
  std::string linear_solver;          // the "Used" column, e.g. SPARSE_SCHUR
  std::string termination;            // e.g. CONVERGENCE, NO_CONVERGENCE
  std::vector<CeresIteration> table;  // empty if progress was not printed
};

// Parses the example's stdout. Throws std::runtime_error naming the first
// FullReport field that is missing or malformed.
CeresReport ParseCeresReport(const std::string& text);

// Ceres' default Solver::Options::min_relative_decrease, which the example
// keeps: a step is accepted when its tr_ratio exceeds it.
inline constexpr double kCeresMinRelativeDecrease = 1e-3;

// (seconds since Solve() began, cost of the current point) for each table
// line; a rejected step keeps the previous cost.
std::vector<std::pair<double, double>> AcceptedCostTrace(
    const CeresReport& report);

}  // namespace vantage::bench
