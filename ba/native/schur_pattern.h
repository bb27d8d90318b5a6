// Internal to ba/native: which blocks of the reduced camera system S are
// nonzero, and where they are stored. Block (j, k), k >= j, is nonzero
// wherever an observation of block j and one of block k see the same
// variable point, or one observation touches both (pose and shared
// intrinsics). Block row j (its blocks k >= j, the diagonal one in full) is
// one dense row-major strip; the strips read in order are then the lower
// triangle of S in compressed columns, which CHOLMOD factors in place (no
// triplets, no copy). Fixed for a problem: computed once.
#pragma once

#include <cstdint>
#include <vector>

#include "ba/native/native_problem.h"

namespace vantage::internal {

class SchurPattern {
 public:
  explicit SchurPattern(const NativeProblem& problem);

  int num_blocks() const { return static_cast<int>(row_base_.size()); }
  // Block row j holds the blocks row_cols(j) (ascending, j first) at row
  // stride row_width(j); block (j, row_cols(j)[n]) starts col_offset(j, n)
  // values into each strip row, and the strip row_base(j) values into S.
  const std::vector<int>& row_cols(int j) const { return row_cols_[j]; }
  int row_width(int j) const { return row_width_[j]; }
  int col_offset(int j, int n) const { return row_koff_[j][n]; }
  int64_t row_base(int j) const { return row_base_[j]; }
  // Values of all strips (S formed), and of the diagonal blocks alone (S
  // not formed, PCG on the implicit S), where block j starts at
  // diagonal_base(j).
  int64_t num_values() const { return s_values_; }
  int64_t num_diagonal_values() const { return diagonal_values_; }
  int64_t diagonal_base(int j) const { return diagonal_base_[j]; }
  // Number of nonzero blocks above or on the diagonal.
  int64_t num_s_blocks() const { return num_s_blocks_; }
  // Their share of the upper triangle's blocks (1 for an empty S).
  double BlockFill() const {
    const double nb = num_blocks();
    return nb > 0 ? num_s_blocks_ / (nb * (nb + 1) / 2) : 1.0;
  }
  // Observations read when forming block row j (the balance of the work).
  double row_work(int j) const { return row_work_[j]; }
  // Floating-point work of forming S once.
  double form_flops() const { return form_flops_; }

 private:
  std::vector<std::vector<int>> row_cols_;
  std::vector<std::vector<int>> row_koff_;
  std::vector<int> row_width_;
  std::vector<int64_t> row_base_;
  std::vector<int64_t> diagonal_base_;
  std::vector<double> row_work_;
  int64_t s_values_ = 0;
  int64_t diagonal_values_ = 0;
  int64_t num_s_blocks_ = 0;
  double form_flops_ = 0;
};

}  // namespace vantage::internal
