// Internal to ba/: the Ceres problem built from a Reconstruction, with the
// bookkeeping of which block holds what. Poses, intrinsics and points are
// copied into contiguous buffers in a fixed order (for determinism and for
// the Schur eliminator's memory access), optimised there, and written back
// by CopyBack().
#pragma once

#include <ceres/loss_function.h>
#include <ceres/ordered_groups.h>
#include <ceres/problem.h>

#include <map>
#include <memory>
#include <set>
#include <unordered_map>
#include <vector>

#include "ba/bundle_adjustment.h"

namespace vantage::internal {

class ReprojectionCache;

struct PoseBlock {
  ImageId image_id = 0;
  CameraId camera_id = 0;
  double* data = nullptr;  // pose (6), followed by intrinsics if merged
  int size = 6;
  bool merged = false;
  bool constant = false;          // the whole block is held
  std::vector<int> held_indices;  // held coordinates if partly variable
};

struct IntrinsicsBlock {
  CameraId camera_id = 0;
  double* data = nullptr;
  int size = 0;
  bool constant = false;
};

class BaProblem {
 public:
  BaProblem(const BundleAdjustmentConfig& config,
            const BundleAdjustmentOptions& options,
            Reconstruction* reconstruction);
  ~BaProblem();

  ceres::Problem& problem() { return *problem_; }
  // Writes merged camera blocks back into the reconstruction.
  void CopyBack();

  const std::vector<PoseBlock>& pose_blocks() const { return pose_blocks_; }
  const std::vector<IntrinsicsBlock>& intrinsics_blocks() const {
    return intrinsics_blocks_;
  }
  const std::vector<double*>& point_blocks() const { return point_blocks_; }
  int num_observations() const { return num_observations_; }
  int num_variable_pose_blocks() const;

  // Points in group 0, cameras in group 1, so Schur eliminates the points.
  std::shared_ptr<ceres::ParameterBlockOrdering> SchurOrdering() const;

 private:
  void AddImages(const BundleAdjustmentConfig& config,
                 const BundleAdjustmentOptions& options);
  PoseBlock MakePoseBlock(
      Image& image, const BundleAdjustmentConfig& config,
      const std::map<CameraId, double*>& shared_intrinsics,
      const std::map<CameraId, std::vector<int>>& held_intrinsics);
  void LayOutCameraBlocks(std::map<CameraId, double*>* shared_intrinsics);
  void LayOutPoints(const std::vector<Image*>& chosen,
                    const std::set<Point3DId>& only);
  void FixGauge(const BundleAdjustmentConfig& config);
  void ApplyHeldIndices();

  Reconstruction* reconstruction_;
  std::unique_ptr<ceres::LossFunction> loss_;  // shared by every residual
  std::unique_ptr<ReprojectionCache> cache_;   // evaluates every residual
  std::unique_ptr<ceres::Problem> problem_;    // destroyed before both
  std::vector<PoseBlock> pose_blocks_;
  std::vector<IntrinsicsBlock> intrinsics_blocks_;
  std::vector<double*> point_blocks_;  // into point_storage_
  std::vector<Point3DId> point_ids_;   // the point of each block
  std::unordered_map<Point3DId, uint32_t> point_slot_;
  std::unique_ptr<double[]> point_storage_;
  std::unique_ptr<double[]> camera_storage_;  // poses, then intrinsics
  int num_observations_ = 0;
};

}  // namespace vantage::internal
