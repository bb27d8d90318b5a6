// Internal to ba/: the diagonal blocks of S^-1 (S^+ for the free gauge)
// that belong to the pose blocks, densely or by selected inversion
// (CovarianceSolver, ba/problem/pose_covariance.h).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ba/problem/pose_covariance.h"

namespace vantage::internal {

// One matrix per pose block of the layout, over its columns (empty for a
// held block); unscaled (sigma^2 is applied by the caller). `*solver` is
// the one asked for, and on return the one that ran (kDense or kSparse).
std::vector<Eigen::MatrixXd> PoseBlockInverse(const BaLayout& layout,
                                              const CovarianceColumns& columns,
                                              const BlockSymmetricMatrix& s,
                                              CovarianceSolver* solver);

}  // namespace vantage::internal
