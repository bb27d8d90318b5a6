// Internal to ba/: per-image pose covariance sigma^2 (J^T J)^-1 restricted
// to the pose blocks, computed through the Schur complement of the points:
//   S = H_cc - sum_points H_cp H_pp^-1 H_pc,   Cov(cameras) = sigma^2 S^-1,
// (S^+, the minimum-norm gauge, when no pose is held), so only the camera
// system is ever inverted, and of it only the pose blocks on the diagonal.
// Both backends build S over the same columns (CovarianceColumns) through
// SchurOfPoints (ba/problem/schur_of_points.h) and share the rest, which is
// here; each feeds it its own Jacobians (ba/native/native_covariance.h,
// ba/ceres/ceres_pose_covariance.h).
#pragma once

#include <Eigen/Core>
#include <map>
#include <vector>

#include "ba/problem/ba_layout.h"
#include "ba/problem/bundle_adjustment_summary.h"
#include "ba/problem/schur_of_points.h"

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

// How the pose blocks of S^-1 (S^+) are found. kDense: S dense (LLT and
// the triangular inverse for a held gauge, an eigen-decomposition for the
// free one), n^3 in time and n^2 in memory. kSparse: a sparse LDL^T with
// selected inversion (ba/problem/selected_inversion.h), and for the free
// gauge the exact move to the minimum-norm gauge
// (ba/problem/gauge_null_space.h); it falls back to kDense where S is not
// as expected (more null directions than the gauge's). kAuto: dense below
// a size, and with the gauge held also for an S with most of its blocks
// nonzero (ba/problem/pose_block_inverse.cc), sparse otherwise.
enum class CovarianceSolver { kAuto, kDense, kSparse };

struct PoseCovarianceResult {
  double sigma2 = 0;  // observation variance estimated from the residuals
  std::map<ImageId, PoseUncertainty> per_image;
  CovarianceSolver solver = CovarianceSolver::kAuto;  // the one that ran
};

// From S over `columns`, the robust cost at the solution and the counts
// that give the degrees of freedom.
PoseCovarianceResult PoseCovarianceFromSchur(
    const BaLayout& layout, const CovarianceColumns& columns,
    const BlockSymmetricMatrix& s, double cost, int num_residuals,
    int num_variable_points, CovarianceSolver solver = CovarianceSolver::kAuto);

}  // namespace vantage::internal
