// Internal to ba/: the "what breaks, and how to tell" table (README),
// measured on a finished bundle adjustment. Each symptom has a measure, a
// threshold with its reason, and, when it fires, the likely cause and the
// fix. It reads the iteration record, the residuals at the solution, the
// diagonal blocks of the Schur complement there and, if computed, the pose
// covariance; it runs the same for both backends (the Jacobians at the
// solution come from a NativeProblem either way).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "ba/ba_layout.h"
#include "ba/native/native_problem.h"
#include "ba/native/schur_system.h"

namespace vantage::internal {

struct DiagnosisInput {
  std::vector<BaStep> steps;
  std::string termination_message;  // why the loop stopped
  bool hit_min_radius = false;      // lambda reached its ceiling
  LinearSolver solver = LinearSolver::kSparseSchur;  // the one used
  LossType loss = LossType::kHuber;
  double loss_scale = 1.0;
  const std::map<ImageId, PoseUncertainty>* uncertainty = nullptr;
};

// `problem` holds Jacobians at the solution and `system` its gradient
// (ComputeGradient); `system`'s elimination is overwritten.
std::vector<BaSymptom> DiagnoseBundle(const BaLayout& layout,
                                      NativeProblem& problem,
                                      SchurSystem& system, ThreadPool& pool,
                                      const DiagnosisInput& input);

}  // namespace vantage::internal
