// Internal to ba/: the "what breaks, and how to tell" table (README),
// measured on a finished bundle adjustment. Each symptom has a measure, a
// threshold with its reason, and, when it fires, the likely cause and the
// fix. It reads the iteration record, the residuals at the solution, the
// diagonal blocks of the Schur complement there and, if computed, the pose
// covariance; it runs the same for both backends (the Jacobians at the
// solution come from a NativeProblem either way: the native backend's own,
// or one evaluated at the Ceres backend's solution).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ba/native/native_problem.h"
#include "ba/native/schur_system.h"
#include "ba/native/thread_pool.h"
#include "ba/problem/ba_layout.h"
#include "ba/problem/bundle_adjustment_summary.h"

namespace vantage::internal {

struct DiagnosisInput {
  std::vector<BaStep> steps;
  bool hit_min_radius = false;  // lambda reached its ceiling
  LinearSolver solver = LinearSolver::kSparseSchur;  // the one used
  LossType loss = LossType::kHuber;
  double loss_scale = 1.0;
  const std::map<ImageId, PoseUncertainty>* uncertainty = nullptr;
};

// The input from the options and a finished run's summary.
DiagnosisInput MakeDiagnosisInput(const BundleAdjustmentOptions& options,
                                  LinearSolver solver,
                                  const BundleAdjustmentSummary& summary,
                                  bool hit_min_radius);

// `problem` holds Jacobians at the solution and `system` its gradient
// (ComputeGradient); `system`'s elimination is overwritten.
std::vector<BaSymptom> DiagnoseBundle(const BaLayout& layout,
                                      NativeProblem& problem,
                                      SchurSystem& system, ThreadPool& pool,
                                      const DiagnosisInput& input);

// The diagnosis of a solution found by another backend (Ceres): evaluates
// the Jacobians at the layout's parameters on options.num_threads threads.
std::vector<BaSymptom> DiagnoseSolution(const BundleAdjustmentOptions& options,
                                        LinearSolver solver,
                                        const BundleAdjustmentSummary& summary,
                                        bool hit_min_radius, BaLayout* layout);

}  // namespace vantage::internal
