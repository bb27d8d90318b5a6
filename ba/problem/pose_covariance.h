// Internal to ba/: per-image pose covariance sigma^2 (J^T J)^-1 restricted
// to the pose blocks, computed through the Schur complement of the points:
//   S = H_cc - sum_points H_cp H_pp^-1 H_pc,   Cov(cameras) = sigma^2 S^-1,
// so only the (small) camera system is ever inverted. Both backends build S
// over the same columns (CovarianceColumns) and share the rest, which is
// here; each builds its S from its own Jacobians (ba/native/
// native_covariance.h, ba/ceres/ceres_pose_covariance.h).
#pragma once

#include <Eigen/Core>
#include <map>
#include <vector>

#include "ba/problem/ba_layout.h"
#include "ba/problem/bundle_adjustment_summary.h"

namespace vantage::internal {

// Columns of S: the free (tangent) coordinates of the variable pose blocks
// in layout order, then those of the variable intrinsics blocks.
struct CovarianceColumns {
  std::vector<int> pose_offset;                // per pose block, -1 if held
  std::vector<std::vector<int>> pose_ambient;  // tangent index -> coordinate
  std::vector<int> intrinsics_offset;          // per intrinsics block, or -1
  std::vector<std::vector<int>> intrinsics_ambient;
  int size = 0;
  bool any_pose_held = false;  // else the gauge is free (seven directions)
};
CovarianceColumns MakeCovarianceColumns(const BaLayout& layout);

struct PoseCovarianceResult {
  double sigma2 = 0;  // observation variance estimated from the residuals
  std::map<ImageId, PoseUncertainty> per_image;
};

// From S over `columns`, the robust cost at the solution and the counts
// that give the degrees of freedom.
PoseCovarianceResult PoseCovarianceFromSchur(const BaLayout& layout,
                                             const CovarianceColumns& columns,
                                             const Eigen::MatrixXd& s,
                                             double cost, int num_residuals,
                                             int num_variable_points);

}  // namespace vantage::internal
