// Internal to ba/native: a BaLayout laid out for the Levenberg-Marquardt
// hot loops.
//  - The reduced (camera-side) system has one block per variable pose block
//    and per variable shared intrinsics block, in layout order; an
//    observation touches at most two of them (its pose or merged camera in
//    slot 0, its shared intrinsics in slot 1).
//  - Observations are grouped by point (the layout's order); each one's
//    corrected residual and Jacobian blocks sit together in one array:
//    r (2) | J slot 0 (2 x s0) | J slot 1 (2 x s1) | J point (2 x 3),
//    row-major, absent slots taking no room.
//  - Held coordinates keep their place in a block and get zero Jacobian
//    columns, so block sizes stay fixed (9 for BAL) and kernels unrolled.
// Evaluation runs on the pool in fixed chunks of points, its partial costs
// summed in chunk order: the result is the same for any thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "ba/native/robust_loss.h"
#include "ba/native/thread_pool.h"
#include "ba/problem/ba_layout.h"

namespace vantage::internal {

struct ReducedBlock {
  int size = 0;
  int offset = 0;            // first scalar index in the reduced system
  int64_t param_offset = 0;  // into the camera parameter array
  std::vector<int> held;     // coordinates held at their value
};

struct NativeObservation {
  int32_t block[2] = {-1, -1};  // reduced block of slot 0 / 1, or -1
  int32_t size[2] = {0, 0};     // their sizes (0 if absent)
  uint32_t point = 0;
  bool point_variable = true;
  uint64_t values = 0;     // offset of r, then the Jacobians
  uint32_t pose = 0;       // the layout's pose block
  int64_t pose_param = 0;  // offsets into the camera parameter array
  int64_t intrinsics_param = -1;
  CameraModelId model = CameraModelId::kBal;
  CostLayout layout = CostLayout::kMerged;
  double xy[2] = {0, 0};
};

class NativeProblem {
 public:
  NativeProblem(BaLayout* layout, LossType loss, double loss_scale);

  // Structure.
  const std::vector<ReducedBlock>& blocks() const { return blocks_; }
  int reduced_size() const { return reduced_size_; }
  // Block size if every block has it and no observation uses slot 1, else
  // 0: the kernels are then compiled for that size.
  int uniform_block_size() const { return uniform_block_size_; }
  int num_points() const { return static_cast<int>(point_begin_.size()) - 1; }
  int64_t num_observations() const {
    return static_cast<int64_t>(observations_.size());
  }
  const std::vector<NativeObservation>& observations() const {
    return observations_;
  }
  // Observations of point i: [point_begin(i), point_begin(i + 1)).
  int64_t point_begin(int i) const { return point_begin_[i]; }
  bool point_variable(int i) const { return point_variable_[i]; }
  // (observation << 1 | slot) of every observation touching block j, in
  // observation order: [row_begin(j), row_begin(j + 1)).
  int64_t row_begin(int j) const { return row_begin_[j]; }
  uint64_t row_entry(int64_t k) const { return row_entries_[k]; }
  // Fixed chunks of points that parallel loops hand out as tasks.
  int num_point_chunks() const {
    return static_cast<int>(chunk_begin_.size()) - 1;
  }
  int chunk_begin(int c) const { return chunk_begin_[c]; }

  // The reduced block of layout pose block i / intrinsics block i, or -1.
  int pose_reduced_block(size_t i) const { return pose_block_[i]; }
  int intrinsics_reduced_block(size_t i) const { return intrinsics_block_[i]; }

  // Values.
  double* cameras() { return cameras_; }  // the layout's buffers
  double* points() { return points_; }
  int64_t num_camera_params() const { return num_camera_params_; }
  const double* values(const NativeObservation& o) const {
    return values_.data() + o.values;
  }
  double* mutable_values(const NativeObservation& o) {
    return values_.data() + o.values;
  }

  // Robust cost (sum of rho / 2) at the given parameters; with
  // `jacobians`, also stores corrected residuals and Jacobians (the
  // parameters must then be the layout's). False if some point projects
  // onto a camera plane.
  // `after_chunk`, if given, runs on each chunk of points right after its
  // evaluation, on the same thread.
  bool Evaluate(const double* cameras, const double* points, bool jacobians,
                ThreadPool& pool, double* cost,
                const std::function<void(int chunk)>& after_chunk = nullptr);
  // Plain squared reprojection errors at the layout's parameters (for the
  // RMS and the diagnosis), in observation order.
  std::vector<double> SquaredErrors(ThreadPool& pool) const;
  const RobustLoss& loss() const { return loss_; }

 private:
  bool EvaluateChunk(int chunk, const double* cameras, const double* points,
                     bool jacobians, double* cost);

  RobustLoss loss_;
  double* cameras_;
  double* points_;
  int64_t num_camera_params_ = 0;
  std::vector<ReducedBlock> blocks_;
  std::vector<int32_t> pose_block_;
  std::vector<int32_t> intrinsics_block_;
  int reduced_size_ = 0;
  int uniform_block_size_ = 0;
  std::vector<NativeObservation> observations_;
  std::vector<int64_t> point_begin_;
  std::vector<bool> point_variable_;
  std::vector<int64_t> row_begin_;
  std::vector<uint64_t> row_entries_;
  std::vector<int> chunk_begin_;
  std::vector<double> values_;
  std::vector<int64_t> pose_param_;             // per layout pose block
  std::vector<RotationWithJacobian> rotation_;  // per pose, per evaluation
  std::vector<double> chunk_cost_;
  std::vector<char> chunk_ok_;
};

}  // namespace vantage::internal
