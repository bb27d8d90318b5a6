// Internal to ba/native: the native backend of AdjustBundle
// (BaBackend::kNative): the layout's problem solved by our
// Levenberg-Marquardt (lm_minimizer.h) with explicit Schur elimination
// (schur_system.h) and one of the reduced camera system solvers
// (reduced_solver.h), on options.num_threads threads.
#pragma once

#include <memory>

#include "ba/native/native_problem.h"
#include "ba/native/reduced_solver.h"
#include "ba/native/schur_system.h"
#include "ba/native/thread_pool.h"
#include "ba/problem/ba_layout.h"
#include "ba/problem/bundle_adjustment_summary.h"

namespace vantage::internal {

class NativeBundleAdjustment {
 public:
  // `solver` is not kSparseCholesky; kAuto is dense or sparse Schur by
  // S's fill (see the .cc), resolved by Solve.
  NativeBundleAdjustment(const BundleAdjustmentOptions& options,
                         LinearSolver solver, BaLayout* layout);
  ~NativeBundleAdjustment();

  // Sets up and runs the minimizer; fills the solver-dependent fields of
  // `summary` (iterations, costs, RMS, times, trace, covariance) and leaves
  // the solution in the layout's buffers.
  void Solve(BundleAdjustmentSummary* summary);

  // After Solve, for the diagnosis (ba/ba_diagnosis.h), which reads the
  // state at the solution rather than evaluating it again: the problem
  // holds the Jacobians at the solution (the last evaluation with
  // Jacobians was of the last accepted state), and the system the
  // structure of S.
  NativeProblem& problem() { return *problem_; }
  SchurSystem& system() { return *system_; }
  ThreadPool& pool() { return *pool_; }
  // Whether the minimizer stopped with lambda at its ceiling.
  bool hit_min_radius() const { return hit_min_radius_; }
  // The reduced camera solver used (kAuto resolved by Solve).
  LinearSolver solver() const { return solver_; }

 private:
  const BundleAdjustmentOptions& options_;
  LinearSolver solver_;
  BaLayout* layout_;
  std::unique_ptr<ThreadPool> pool_;
  std::unique_ptr<NativeProblem> problem_;
  std::unique_ptr<SchurSystem> system_;
  std::unique_ptr<ReducedSolver> reduced_;
  bool hit_min_radius_ = false;
};

}  // namespace vantage::internal
