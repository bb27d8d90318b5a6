// Internal to ba/native: the plain Levenberg-Marquardt step, the baseline
// the fast paths (Schur elimination, the reduced camera solvers) are tested
// against. The whole damped normal equations
//   (J^T J + D) d = -J^T r
// over (the reduced coordinates, then 3 per point) are assembled from the
// problem's Jacobians and solved by a sparse Cholesky factorisation (Eigen's
// simplicial LLT), with no elimination and nothing shared with
// schur_system.h but the Jacobians. Held coordinates get a unit pivot, as
// the Schur system gives them, so their step is zero. It factors the whole
// system: for tests and checks, not for the loop.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "ba/native/native_problem.h"

namespace vantage::internal {

// `problem` holds Jacobians (an evaluation with jacobians = true); the
// damping D is `dc` on the reduced coordinates and `dp` (3 per point) on
// the points. The step d, or nothing if J^T J + D is not positive definite.
std::optional<Eigen::VectorXd> ReferenceStep(const NativeProblem& problem,
                                             const std::vector<double>& dc,
                                             const std::vector<double>& dp);

}  // namespace vantage::internal
