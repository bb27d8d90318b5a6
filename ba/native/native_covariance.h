// Internal to ba/native: pose covariance from the native problem's
// Jacobians at the solution (corrected by the robust loss, as Ceres'), over
// the same columns as the Ceres backend (ba/problem/pose_covariance.h), so
// that both backends report the same uncertainty.
#pragma once

#include "ba/native/native_problem.h"
#include "ba/native/schur_system.h"
#include "ba/native/thread_pool.h"
#include "ba/problem/pose_covariance.h"

namespace vantage::internal {

// `problem` must hold Jacobians evaluated at the layout's parameters, and
// `cost` the robust cost there. S is formed by `system` (undamped, on the
// BA's threads); if some point's block cannot be eliminated undamped, it is
// assembled point by point instead, leaving such points uneliminated.
PoseCovarianceResult EstimateNativePoseCovariance(const BaLayout& layout,
                                                  const NativeProblem& problem,
                                                  SchurSystem& system,
                                                  ThreadPool& pool,
                                                  double cost);

}  // namespace vantage::internal
