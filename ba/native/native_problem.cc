#include "ba/native/native_problem.h"

#include <algorithm>

#include "ba/native/observation_jacobian.h"

namespace vantage::internal {

namespace {

// Points per evaluation task: large enough that handing out a task costs
// nothing next to it, small enough that 2 threads finish together.
constexpr int kPointsPerChunk = 512;

}  // namespace

NativeProblem::NativeProblem(BaLayout* layout, LossType loss, double loss_scale)
    : loss_(loss, loss_scale),
      cameras_(layout->camera_values()),
      points_(layout->point_values()),
      num_camera_params_(layout->num_camera_values()) {
  // Reduced blocks: variable pose blocks, then variable intrinsics blocks.
  std::vector<int32_t>& pose_block = pose_block_;
  std::vector<int32_t>& intrinsics_block = intrinsics_block_;
  pose_block.assign(layout->pose_blocks().size(), -1);
  intrinsics_block.assign(layout->intrinsics_blocks().size(), -1);
  auto add_block = [&](const double* data, int size,
                       const std::vector<int>& held) {
    ReducedBlock b;
    b.size = size;
    b.offset = reduced_size_;
    b.param_offset = data - cameras_;
    b.held = held;
    reduced_size_ += size;
    blocks_.push_back(b);
    return static_cast<int32_t>(blocks_.size() - 1);
  };
  for (size_t i = 0; i < layout->pose_blocks().size(); ++i) {
    const PoseBlock& b = layout->pose_blocks()[i];
    if (b.used && !b.constant) {
      pose_block[i] = add_block(b.data, b.size, b.held_indices);
    }
  }
  for (size_t i = 0; i < layout->intrinsics_blocks().size(); ++i) {
    const IntrinsicsBlock& b = layout->intrinsics_blocks()[i];
    if (b.used && !b.constant) {
      intrinsics_block[i] = add_block(b.data, b.size, b.held_indices);
    }
  }

  const auto& obs = layout->observations();
  const int num_points = static_cast<int>(layout->point_blocks().size());
  point_variable_ = layout->point_constant();
  point_variable_.flip();
  point_begin_.assign(num_points + 1, 0);
  observations_.resize(obs.size());
  uint64_t next_value = 0;
  bool uniform = true;
  for (size_t k = 0; k < obs.size(); ++k) {
    const LayoutObservation& lo = obs[k];
    NativeObservation& o = observations_[k];
    const PoseBlock& pose = layout->pose_blocks()[lo.pose_block];
    o.block[0] = pose_block[lo.pose_block];
    if (lo.intrinsics_block >= 0) {
      o.block[1] = intrinsics_block[lo.intrinsics_block];
      o.intrinsics_param =
          layout->intrinsics_blocks()[lo.intrinsics_block].data - cameras_;
    }
    for (int s = 0; s < 2; ++s) {
      o.size[s] = o.block[s] >= 0 ? blocks_[o.block[s]].size : 0;
    }
    o.point = lo.point;
    o.point_variable = point_variable_[lo.point];
    o.values = next_value;
    next_value += 2 + 2 * (o.size[0] + o.size[1]) + 6;
    o.pose = lo.pose_block;
    o.pose_param = pose.data - cameras_;
    o.model = lo.model;
    o.layout = lo.layout;
    o.xy[0] = lo.xy[0];
    o.xy[1] = lo.xy[1];
    ++point_begin_[lo.point + 1];
    if (o.block[1] >= 0) uniform = false;
  }
  for (int i = 0; i < num_points; ++i) point_begin_[i + 1] += point_begin_[i];
  values_.assign(next_value, 0.0);

  if (uniform && !blocks_.empty()) {
    uniform_block_size_ = blocks_[0].size;
    for (const ReducedBlock& b : blocks_) {
      if (b.size != uniform_block_size_) uniform_block_size_ = 0;
    }
  }

  // Row entries: per block, the (observation, slot) pairs touching it.
  row_begin_.assign(blocks_.size() + 1, 0);
  for (const NativeObservation& o : observations_) {
    for (int s = 0; s < 2; ++s) {
      if (o.block[s] >= 0) ++row_begin_[o.block[s] + 1];
    }
  }
  for (size_t j = 0; j < blocks_.size(); ++j) {
    row_begin_[j + 1] += row_begin_[j];
  }
  row_entries_.resize(row_begin_.back());
  std::vector<int64_t> fill(row_begin_.begin(), row_begin_.end() - 1);
  for (size_t k = 0; k < observations_.size(); ++k) {
    for (int s = 0; s < 2; ++s) {
      const int32_t j = observations_[k].block[s];
      if (j >= 0) row_entries_[fill[j]++] = (uint64_t{k} << 1) | s;
    }
  }

  for (const PoseBlock& b : layout->pose_blocks()) {
    pose_param_.push_back(b.data - cameras_);
  }
  rotation_.resize(pose_param_.size());
  for (int c = 0; c < num_points; c += kPointsPerChunk) {
    chunk_begin_.push_back(c);
  }
  chunk_begin_.push_back(num_points);
  chunk_cost_.assign(num_point_chunks(), 0.0);
  chunk_ok_.assign(num_point_chunks(), 1);
}

bool NativeProblem::EvaluateChunk(int chunk, const double* cameras,
                                  const double* points, bool jacobians,
                                  double* cost) {
  double sum = 0;
  const int64_t begin = point_begin_[chunk_begin_[chunk]];
  const int64_t end = point_begin_[chunk_begin_[chunk + 1]];
  double scratch[2];
  for (int64_t k = begin; k < end; ++k) {
    const NativeObservation& o = observations_[k];
    const double* pose = cameras + o.pose_param;
    const double* point = points + 3 * o.point;
    double* out = jacobians ? values_.data() + o.values : scratch;
    double* j[3] = {nullptr, nullptr, nullptr};
    int sizes[3] = {0, 0, 0};
    int count = 0;
    if (jacobians) {
      double* next = out + 2;
      double* slot[2] = {nullptr, nullptr};
      for (int s = 0; s < 2; ++s) {
        if (o.size[s] > 0) slot[s] = next;
        next += 2 * o.size[s];
      }
      double* j_point = o.point_variable ? next : nullptr;
      if (o.layout == CostLayout::kMerged) {
        j[0] = slot[0], j[1] = j_point;
        sizes[0] = o.size[0], sizes[1] = 3;
        count = 2;
      } else {
        j[0] = slot[0], j[1] = slot[1], j[2] = j_point;
        sizes[0] = o.size[0], sizes[1] = o.size[1], sizes[2] = 3;
        count = 3;
      }
    }
    const double* blocks[3];
    if (o.layout == CostLayout::kMerged) {
      blocks[0] = pose, blocks[1] = point;
    } else {
      blocks[0] = pose, blocks[1] = cameras + o.intrinsics_param;
      blocks[2] = point;
    }
    if (!EvaluateReprojectionBlocks(o.model, o.layout, rotation_[o.pose],
                                    blocks, o.xy, out,
                                    jacobians ? j : nullptr)) {
      return false;
    }
    if (!jacobians) {
      sum += loss_.Evaluate(out[0] * out[0] + out[1] * out[1]).rho;
      continue;
    }
    // Held coordinates: zero columns (their step is then zero).
    for (int s = 0; s < 2; ++s) {
      if (o.block[s] < 0) continue;
      const ReducedBlock& b = blocks_[o.block[s]];
      if (b.held.empty()) continue;
      double* js = out + SlotJacobianOffset(o, s);
      for (int c : b.held) js[c] = js[b.size + c] = 0.0;
    }
    sum += loss_.Correct(out, j, sizes, count);
  }
  *cost = 0.5 * sum;
  return true;
}

bool NativeProblem::Evaluate(
    const double* cameras, const double* points, bool jacobians,
    ThreadPool& pool, double* cost,
    const std::function<void(int chunk)>& after_chunk) {
  for (size_t i = 0; i < pose_param_.size(); ++i) {
    rotation_[i] = AngleAxisRotation(cameras + pose_param_[i]);
  }
  pool.ParallelFor(num_point_chunks(), [&](int64_t c) {
    chunk_ok_[c] = EvaluateChunk(static_cast<int>(c), cameras, points,
                                 jacobians, &chunk_cost_[c]);
    if (chunk_ok_[c] && after_chunk) after_chunk(static_cast<int>(c));
  });
  double total = 0;
  for (int c = 0; c < num_point_chunks(); ++c) {
    if (!chunk_ok_[c]) return false;
    total += chunk_cost_[c];
  }
  *cost = total;
  return true;
}

std::vector<double> NativeProblem::SquaredErrors(ThreadPool& pool) const {
  std::vector<double> out(observations_.size(), 0.0);
  pool.ParallelFor(num_point_chunks(), [&](int64_t c) {
    const int64_t begin = point_begin_[chunk_begin_[c]];
    const int64_t end = point_begin_[chunk_begin_[c + 1]];
    for (int64_t k = begin; k < end; ++k) {
      const NativeObservation& o = observations_[k];
      const double* blocks[3];
      const double* pose = cameras_ + o.pose_param;
      const double* point = points_ + 3 * o.point;
      if (o.layout == CostLayout::kMerged) {
        blocks[0] = pose, blocks[1] = point;
      } else {
        blocks[0] = pose, blocks[1] = cameras_ + o.intrinsics_param;
        blocks[2] = point;
      }
      double r[2];
      if (EvaluateReprojectionBlocks(o.model, o.layout, blocks, o.xy, r,
                                     nullptr)) {
        out[k] = r[0] * r[0] + r[1] * r[1];
      }
    }
  });
  return out;
}

}  // namespace vantage::internal
