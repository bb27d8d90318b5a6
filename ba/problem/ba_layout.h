// Internal to ba/: what a bundle adjustment problem holds, independent of
// the solver that runs it (Ceres or the native Levenberg-Marquardt). Poses,
// intrinsics and points are copied into contiguous buffers in a fixed order
// (for determinism and memory access), optimised there, and written back by
// CopyBack(). Held coordinates (gauge, refinement mode, constant blocks) are
// decided here once, so both backends solve exactly the same problem.
#pragma once

#include <map>
#include <memory>
#include <set>
#include <unordered_map>
#include <vector>

#include "ba/problem/bundle_adjustment_options.h"
#include "ba/problem/reprojection_cost.h"

namespace vantage::internal {

struct PoseBlock {
  ImageId image_id = 0;
  CameraId camera_id = 0;
  double* data = nullptr;  // pose (6), followed by intrinsics if merged
  int size = 6;
  bool merged = false;
  bool constant = false;          // the whole block is held
  bool used = false;              // some observation refers to it
  std::vector<int> held_indices;  // held coordinates if partly variable
};

struct IntrinsicsBlock {
  CameraId camera_id = 0;
  double* data = nullptr;
  int size = 0;
  bool constant = false;
  bool used = false;
  std::vector<int> held_indices;  // held coordinates if partly variable
};

// One observation, in the order of its point (points in storage order).
struct LayoutObservation {
  uint32_t pose_block = 0;        // index into pose_blocks()
  int32_t intrinsics_block = -1;  // index into intrinsics_blocks(), or -1
  uint32_t point = 0;             // index into point_blocks()
  CameraModelId model = CameraModelId::kBal;
  CostLayout layout = CostLayout::kMerged;
  double xy[2] = {0, 0};
};

// The reconstruction's points in id order, found by id without a tree
// search: a direct table when the ids are dense, else a binary search.
class PointLookup {
 public:
  // Indexes the `wanted` ids (sorted, unique) that `points` holds, in id
  // order: the points one adjustment can touch, so that a local
  // adjustment costs what its window sees, not a walk over every point of
  // the model.
  PointLookup(std::map<Point3DId, Point3D>& points,
              const std::vector<Point3DId>& wanted);
  int64_t Find(Point3DId id) const;  // index in id order, or -1
  Point3D* point(int64_t k) const { return ptrs_[k]; }
  Point3DId id(int64_t k) const { return ids_[k]; }
  size_t size() const { return ids_.size(); }

 private:
  std::vector<Point3DId> ids_;
  std::vector<Point3D*> ptrs_;
  std::vector<int64_t> dense_;
};

class BaLayout {
 public:
  BaLayout(const BundleAdjustmentConfig& config,
           const BundleAdjustmentOptions& options,
           Reconstruction* reconstruction);

  // Writes the buffers back into the reconstruction.
  void CopyBack();

  const std::vector<PoseBlock>& pose_blocks() const { return pose_blocks_; }
  const std::vector<IntrinsicsBlock>& intrinsics_blocks() const {
    return intrinsics_blocks_;
  }
  const std::vector<double*>& point_blocks() const { return point_blocks_; }
  const std::vector<bool>& point_constant() const { return point_constant_; }
  const std::vector<LayoutObservation>& observations() const {
    return observations_;
  }
  int num_observations() const {
    return static_cast<int>(observations_.size());
  }
  // The point block of a point, or -1 if it takes no part.
  int64_t PointBlockOf(Point3DId id) const;
  // Pose blocks with a free coordinate and an observation.
  int num_variable_pose_blocks() const;
  // The contiguous buffers every block points into: poses (with merged
  // intrinsics), then shared intrinsics; points, three values each.
  double* camera_values() { return camera_storage_.get(); }
  int64_t num_camera_values() const { return num_camera_values_; }
  double* point_values() { return point_storage_.get(); }
  // The camera parameters of observation `o`'s model (merged: after the
  // pose; split: the intrinsics block).
  const double* intrinsics_of(const LayoutObservation& o) const;

 private:
  void AddImages(const BundleAdjustmentConfig& config,
                 const BundleAdjustmentOptions& options);
  PoseBlock MakePoseBlock(
      Image& image, const BundleAdjustmentConfig& config,
      const std::map<CameraId, bool>& shared,
      const std::map<CameraId, std::vector<int>>& held_intrinsics);
  void LayOutCameraBlocks();
  void LayOutPoints(const std::vector<Image*>& chosen,
                    const std::set<Point3DId>& only);
  void FixGauge(const BundleAdjustmentConfig& config);
  void NormaliseHeldIndices();

  Reconstruction* reconstruction_;
  std::vector<PoseBlock> pose_blocks_;
  std::vector<IntrinsicsBlock> intrinsics_blocks_;
  std::vector<double*> point_blocks_;  // into point_storage_
  std::vector<bool> point_constant_;
  std::vector<Point3DId> point_ids_;  // the point of each block
  std::vector<Point3D*> point_ptr_;   // and where it lives
  std::unique_ptr<PointLookup> lookup_;
  std::vector<int64_t> slot_of_lookup_;  // lookup index -> block, or -1
  std::unique_ptr<double[]> point_storage_;
  std::unique_ptr<double[]> camera_storage_;  // poses, then intrinsics
  int64_t num_camera_values_ = 0;
  std::vector<LayoutObservation> observations_;
};

}  // namespace vantage::internal
