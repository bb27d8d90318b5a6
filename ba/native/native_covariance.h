// Internal to ba/native: pose covariance from the native problem's
// Jacobians at the solution (corrected by the robust loss, as Ceres'), over
// the same columns as the Ceres backend (ba/problem/pose_covariance.h), so
// that both backends report the same uncertainty.
#pragma once

#include "ba/native/native_problem.h"
#include "ba/problem/pose_covariance.h"

namespace vantage::internal {

// `problem` must hold Jacobians evaluated at the layout's parameters, and
// `cost` the robust cost there.
PoseCovarianceResult EstimateNativePoseCovariance(const BaLayout& layout,
                                                  const NativeProblem& problem,
                                                  double cost);

}  // namespace vantage::internal
