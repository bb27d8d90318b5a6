#include "ba/native/schur_pattern.h"

#include <algorithm>

namespace vantage::internal {

SchurPattern::SchurPattern(const NativeProblem& p) {
  const int num_blocks = static_cast<int>(p.blocks().size());
  std::vector<int> mark(num_blocks, -1);
  row_cols_.resize(num_blocks);
  row_koff_.resize(num_blocks);
  row_width_.assign(num_blocks, 0);
  row_base_.assign(num_blocks, 0);
  diagonal_base_.assign(num_blocks, 0);
  row_work_.assign(num_blocks, 0.0);
  const auto& obs = p.observations();
  for (int j = 0; j < num_blocks; ++j) {
    std::vector<int>& cols = row_cols_[j];
    auto add = [&](int k) {
      if (k >= j && mark[k] != j) {
        mark[k] = j;
        cols.push_back(k);
      }
    };
    add(j);
    const int sj = p.blocks()[j].size;
    for (int64_t e = p.row_begin(j); e < p.row_begin(j + 1); ++e) {
      const NativeObservation& ox = obs[p.row_entry(e) >> 1];
      if (!ox.point_variable) {
        // No point elimination: only the blocks this observation touches.
        for (int b = 0; b < 2; ++b) {
          if (ox.block[b] >= 0) add(ox.block[b]);
        }
        row_work_[j] += 1;
        continue;
      }
      const int64_t begin = p.point_begin(ox.point);
      const int64_t end = p.point_begin(ox.point + 1);
      for (int64_t y = begin; y < end; ++y) {
        for (int b = 0; b < 2; ++b) {
          const int k = obs[y].block[b];
          if (k < 0) continue;
          add(k);
          // One term J_a^T N J_b in multiply-adds: 12 for the 2 x 2
          // middle N, 2 sj (sk + 2) for T = J_a^T N and T J_b.
          if (k >= j) form_flops_ += 2.0 * sj * (obs[y].size[b] + 2) + 12;
        }
      }
      row_work_[j] += static_cast<double>(end - begin);
    }
    std::sort(cols.begin(), cols.end());
    int width = 0;
    for (int k : cols) {
      row_koff_[j].push_back(width);
      width += p.blocks()[k].size;
    }
    row_width_[j] = width;
    row_base_[j] = s_values_;
    s_values_ += static_cast<int64_t>(sj) * width;
    num_s_blocks_ += static_cast<int64_t>(cols.size());
    diagonal_base_[j] = diagonal_values_;
    diagonal_values_ += static_cast<int64_t>(sj) * sj;
  }
}

}  // namespace vantage::internal
