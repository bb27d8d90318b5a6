// Internal to ba/ceres: the Ceres problem of a BaLayout (the reference
// backend): one residual block per observation, evaluated by a
// ReprojectionCache, held coordinates as constant blocks or subset
// manifolds.
#pragma once

#include <ceres/loss_function.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>

#include <map>
#include <memory>
#include <vector>

#include "ba/problem/ba_layout.h"

namespace vantage::internal {

class ReprojectionCache;

class CeresProblem {
 public:
  // `priors` (may be null or empty): a residual block (xyz - X) / sigma per
  // prior on a point of the layout, without the robust loss.
  CeresProblem(const BundleAdjustmentOptions& options, BaLayout* layout,
               const std::map<Point3DId, PointPrior>* priors = nullptr);
  ~CeresProblem();

  ceres::Problem& problem() { return *problem_; }
  const BaLayout& layout() const { return *layout_; }
  const std::vector<PoseBlock>& pose_blocks() const {
    return layout_->pose_blocks();
  }
  const std::vector<IntrinsicsBlock>& intrinsics_blocks() const {
    return layout_->intrinsics_blocks();
  }
  const std::vector<double*>& point_blocks() const {
    return layout_->point_blocks();
  }
  int num_observations() const { return layout_->num_observations(); }
  int num_variable_pose_blocks() const {
    return layout_->num_variable_pose_blocks();
  }

  // The prior blocks (empty without priors): left out of the pixel RMS.
  const std::vector<ceres::ResidualBlockId>& prior_blocks() const {
    return prior_blocks_;
  }
  const std::vector<ceres::ResidualBlockId>& reprojection_blocks() const {
    return reprojection_blocks_;
  }

  // Points in group 0, cameras in group 1, so Schur eliminates the points.
  std::shared_ptr<ceres::ParameterBlockOrdering> SchurOrdering() const;

 private:
  BaLayout* layout_;
  std::unique_ptr<ceres::LossFunction> loss_;  // shared by every residual
  std::unique_ptr<ReprojectionCache> cache_;   // evaluates every residual
  std::unique_ptr<ceres::Problem> problem_;    // destroyed before both
  std::vector<ceres::ResidualBlockId> reprojection_blocks_;
  std::vector<ceres::ResidualBlockId> prior_blocks_;
};

}  // namespace vantage::internal
