// Internal to ba/ceres: the Ceres backend's pose covariance, S from Ceres'
// (robust) Jacobian at the solution over the shared columns
// (ba/problem/pose_covariance.h), so that both backends report the same
// uncertainty.
#pragma once

#include "ba/ceres/ceres_problem.h"
#include "ba/problem/pose_covariance.h"

namespace vantage::internal {

// S of Ceres' Jacobian at the current parameters, with what the
// covariance needs beside it.
struct CeresSchur {
  CovarianceColumns columns;
  BlockSymmetricMatrix s;
  double cost = 0;
  int num_residuals = 0;
  int num_variable_points = 0;
};
CeresSchur CeresSchurOfPoints(CeresProblem& ba);

PoseCovarianceResult EstimatePoseCovariance(
    CeresProblem& ba, CovarianceSolver solver = CovarianceSolver::kAuto);

}  // namespace vantage::internal
