#include "ba/native/schur_schedule.h"

#include <algorithm>

#include "ba/native/observation_jacobian.h"
#include "ba/native/schur_former.h"

namespace vantage::internal {

namespace {

// The partitions' copies of S at most: beyond it (thousands of cameras), S
// is formed by rows, which needs no copy.
constexpr int64_t kMaxPartitionBytes = int64_t{256} << 20;
// A tile's observations (values and P): about half a 1 MB L2 cache.
constexpr uint64_t kTileBytes = 512 * 1024;
// What forming S reads of one observation, counted at BAL's size.
constexpr uint64_t kBytesPerObservation =
    sizeof(double) * (kBalObservationValues + kPValues);

}  // namespace

SchurSchedule::SchurSchedule(const NativeProblem& p,
                             const SchurPattern& pattern)
    : num_blocks_(pattern.num_blocks()) {
  const int num_blocks = num_blocks_;
  const int num_points = p.num_points();
  row_order_.resize(num_blocks);
  for (int j = 0; j < num_blocks; ++j) row_order_[j] = j;
  std::stable_sort(row_order_.begin(), row_order_.end(), [&](int a, int b) {
    return pattern.row_work(a) > pattern.row_work(b);
  });
  // Groups of rows of about equal work, taken from the heaviest down, and
  // tiles of points whose observations' values fit in a cache.
  double total_work = 0;
  for (int j = 0; j < num_blocks; ++j) total_work += pattern.row_work(j);
  const double group_work =
      std::max(1.0, total_work / std::max(1, num_blocks / kRowsPerGroup));
  std::vector<int> group;
  double in_group = 0;
  for (int j : row_order_) {
    group.push_back(j);
    in_group += pattern.row_work(j);
    if (in_group >= group_work ||
        static_cast<int>(group.size()) >= 2 * kRowsPerGroup) {
      groups_.push_back(group);
      group.clear();
      in_group = 0;
    }
  }
  if (!group.empty()) groups_.push_back(group);
  // Point by point when the partitions' copies of S are small (see
  // kMaxPartitionBytes); the block offset table is then nb^2 entries.
  if (kPartitions * (pattern.num_values() + 3 * p.reduced_size()) * 8 <=
      kMaxPartitionBytes) {
    // The copies hold each block contiguously (block-major), where S's
    // strips spread a block's rows a strip's width apart: a block update
    // then touches about half the cache lines, and forming S by points
    // waits on memory rather than arithmetic (measured on bonsai, 292
    // images of one camera: the update's loads and stores were most of
    // its samples). The copies' sum writes each value to its strip place.
    block_offset_.assign(static_cast<size_t>(num_blocks) * num_blocks, -1);
    copy_to_s_.resize(pattern.num_values());
    int64_t next = 0;
    for (int j = 0; j < num_blocks; ++j) {
      const int rows = p.blocks()[j].size;
      for (size_t n = 0; n < pattern.row_cols(j).size(); ++n) {
        const int k = pattern.row_cols(j)[n];
        const int cols = p.blocks()[k].size;
        block_offset_[static_cast<size_t>(j) * num_blocks + k] =
            static_cast<int32_t>(next);
        const int64_t strip =
            pattern.row_base(j) + pattern.col_offset(j, static_cast<int>(n));
        for (int r = 0; r < rows; ++r) {
          for (int c = 0; c < cols; ++c) {
            copy_to_s_[next++] = static_cast<uint32_t>(
                strip + static_cast<int64_t>(r) * pattern.row_width(j) + c);
          }
        }
      }
    }
    partition_begin_.push_back(0);
    const int64_t per = (p.num_observations() + kPartitions - 1) / kPartitions;
    for (int i = 0, part = 1; i < num_points && part < kPartitions; ++i) {
      if (p.point_begin(i + 1) >= per * part) {
        partition_begin_.push_back(i + 1);
        ++part;
      }
    }
    while (static_cast<int>(partition_begin_.size()) <= kPartitions) {
      partition_begin_.push_back(num_points);
    }
  }
  tile_obs_.push_back(0);
  uint64_t tile_bytes = 0;
  for (int i = 0; i < num_points; ++i) {
    const int64_t n = p.point_begin(i + 1) - p.point_begin(i);
    tile_bytes += static_cast<uint64_t>(n) * kBytesPerObservation;
    if (tile_bytes >= kTileBytes) {
      tile_obs_.push_back(p.point_begin(i + 1));
      tile_bytes = 0;
    }
  }
  if (tile_obs_.back() != static_cast<uint64_t>(p.num_observations())) {
    tile_obs_.push_back(p.num_observations());
  }
}

}  // namespace vantage::internal
