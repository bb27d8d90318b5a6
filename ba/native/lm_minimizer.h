// Internal to ba/native: the Levenberg-Marquardt loop.
//
// Damping follows Ceres' trust-region rule (trust_region.h): the damped
// system is (H + D / radius) d = -g with D = diag(H) in Jacobi-scaled
// coordinates (scale 1 / (1 + |column|) fixed at iteration 0), clamped to
// [1e-6, 1e32]. A step is accepted when the gain ratio (actual over model
// decrease) exceeds 1e-3. Stops as Ceres does, checked in this order: the
// radius at or below 1e-32 (lambda at its ceiling), the iteration limit,
// the gradient tolerance (max |g| <= tol, after an accepted step), 5
// consecutive invalid steps, the parameter tolerance (|d| <= tol (|x| +
// tol)) and the function tolerance (|cost change| <= tol cost).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "ba/native/native_problem.h"
#include "ba/native/reduced_solver.h"
#include "ba/native/schur_system.h"
#include "ba/native/trust_region.h"

namespace vantage::internal {

struct LmOptions {
  int max_iterations = 50;
  double function_tolerance = 1e-6;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  bool print_progress = false;
};

struct LmIteration {
  int iteration = 0;
  double cost = 0;         // after the iteration (the kept state)
  double cost_change = 0;  // of the candidate, positive if lower
  double gradient_max_norm = 0;
  double step_norm = 0;
  double relative_decrease = 0;  // gain ratio
  double radius = 0;             // after the update
  bool accepted = false;
  bool valid = true;  // the linear solve and the model gave a usable step
  int linear_iterations = 0;
  double seconds = 0;  // cumulative
};

struct LmResult {
  std::string termination = "FAILURE";
  std::string message;
  bool usable = false;
  bool hit_min_radius = false;  // stopped with lambda at its ceiling
  double initial_cost = 0;
  double final_cost = 0;
  int iterations = 0;  // after iteration 0
  int successful_iterations = 0;
  double jacobian_seconds = 0;
  double residual_seconds = 0;
  double linear_solver_seconds = 0;
  double total_seconds = 0;
  std::vector<LmIteration> trace;
};

LmResult MinimizeLm(NativeProblem& problem, SchurSystem& system,
                    ReducedSolver& solver, ThreadPool& pool,
                    const LmOptions& options);

}  // namespace vantage::internal
