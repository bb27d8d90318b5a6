// Internal to ba/: per-image pose covariance sigma^2 (J^T J)^-1 restricted
// to the pose blocks, computed through the Schur complement of the points:
//   S = H_cc - sum_points H_cp H_pp^-1 H_pc,   Cov(cameras) = sigma^2 S^-1,
// so only the (small) camera system is ever inverted.
#pragma once

#include <map>

#include "ba/ba_problem.h"

namespace vantage::internal {

struct PoseCovarianceResult {
  double sigma2 = 0;  // observation variance estimated from the residuals
  std::map<ImageId, PoseUncertainty> per_image;
};

PoseCovarianceResult EstimatePoseCovariance(BaProblem& ba);

}  // namespace vantage::internal
