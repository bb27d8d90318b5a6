// Internal to ba/ceres: the Ceres backend's pose covariance, S from Ceres'
// (robust) Jacobian at the solution over the shared columns
// (ba/problem/pose_covariance.h), so that both backends report the same
// uncertainty.
#pragma once

#include "ba/ceres/ceres_problem.h"
#include "ba/problem/pose_covariance.h"

namespace vantage::internal {

PoseCovarianceResult EstimatePoseCovariance(CeresProblem& ba);

}  // namespace vantage::internal
