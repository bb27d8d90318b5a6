// Internal to ba/native: how the pool's tasks share the work of forming S
// (schur_former.h), fixed for a problem so that every sum is taken in the
// same order whatever the number of threads: no locks, and the same bits.
//  - By points, while S is small enough to copy (kMaxPartitionBytes): a
//    fixed number of partitions of the points, each summed into its own
//    copy of S, the copies then added in partition order.
//  - By rows otherwise (thousands of cameras): groups of block rows of
//    about equal work, each row written by one task, walking the points
//    tile by tile so that a tile's observations stay in cache for every
//    row of the group that reads them.
#pragma once

#include <cstdint>
#include <vector>

#include "ba/native/native_problem.h"
#include "ba/native/schur_pattern.h"

namespace vantage::internal {

class SchurSchedule {
 public:
  // Point partitions when forming by points: fixed (not one per thread)
  // for determinism; 4 keep 2 threads busy on a shared machine.
  static constexpr int kPartitions = 4;
  // Rows per group when forming by rows: enough rows share a tile's
  // observations to reuse them from cache, and enough tasks remain to
  // balance 2 threads (16 rows: 4 tasks). A group has at most twice this.
  static constexpr int kRowsPerGroup = 4;

  SchurSchedule(const NativeProblem& problem, const SchurPattern& pattern);

  // Block rows by decreasing work, for balance (the implicit product's
  // tasks follow it too).
  const std::vector<int>& row_order() const { return row_order_; }

  bool by_points() const { return !block_offset_.empty(); }
  // By points: partition q holds points [partition_begin(q),
  // partition_begin(q + 1)); in a partition's copy of S, block (j, k) is
  // stored row-major and contiguous from block_offset(j, k) (-1: not in
  // the pattern), and value v of the copy is value copy_to_s(v) of S's
  // strips.
  int partition_begin(int q) const { return partition_begin_[q]; }
  int32_t block_offset(int j, int k) const {
    return block_offset_[static_cast<size_t>(j) * num_blocks_ + k];
  }
  uint32_t copy_to_s(int64_t v) const { return copy_to_s_[v]; }

  // By rows: the rows each task forms, and the first observation of each
  // tile (the last entry is the number of observations).
  const std::vector<std::vector<int>>& groups() const { return groups_; }
  const std::vector<uint64_t>& tile_begin() const { return tile_obs_; }

 private:
  int num_blocks_ = 0;
  std::vector<int> row_order_;
  std::vector<std::vector<int>> groups_;
  std::vector<uint64_t> tile_obs_;
  std::vector<int32_t> block_offset_;
  std::vector<uint32_t> copy_to_s_;
  std::vector<int> partition_begin_;
};

}  // namespace vantage::internal
