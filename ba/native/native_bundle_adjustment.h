// Internal to ba/: the native backend of AdjustBundle (BaBackend::kNative):
// the layout's problem solved by our Levenberg-Marquardt (lm_minimizer.h)
// with explicit Schur elimination (schur_system.h) and one of the reduced
// camera system solvers (reduced_solver.h), on options.num_threads threads.
#pragma once

#include "ba/ba_layout.h"

namespace vantage::internal {

// Fills the solver-dependent fields of `summary` (iterations, costs, RMS,
// times, trace, covariance, diagnosis); `solver` is resolved (not kAuto,
// not kSparseCholesky). Leaves the solution in the layout's buffers.
void AdjustBundleNative(const BundleAdjustmentOptions& options,
                        LinearSolver solver, BaLayout* layout,
                        BundleAdjustmentSummary* summary);

// The diagnosis of a solution found by another backend: evaluates the
// Jacobians at the layout's parameters on options.num_threads threads.
std::vector<BaSymptom> DiagnoseSolution(const BundleAdjustmentOptions& options,
                                        LinearSolver solver,
                                        const BundleAdjustmentSummary& summary,
                                        bool hit_min_radius, BaLayout* layout);

}  // namespace vantage::internal
