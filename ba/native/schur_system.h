// Internal to ba/native: the damped normal equations of a NativeProblem
// with the points eliminated, block by block (the Schur complement):
//
//   [U + Dc   W    ] [dc]   [-gc]      S = U + Dc - W (V + Dp)^-1 W^T
//   [W^T      V + Dp] [dp] = [-gp]  =>  S dc = -gc + W (V + Dp)^-1 gp
//                                       dp = (V + Dp)^-1 (-gp - W^T dc)
//
// exactly (not an approximation): S is the normal matrix of the cameras
// once each point's 3x3 block is solved for. With J_c, J_p an
// observation's camera and point Jacobians, W V*^-1 W^T sums, over pairs of
// observations a, b of one point, J_ca^T (J_pa V*^-1 J_pb^T) J_cb: a 2x2
// middle, which is cheaper than the 9x3 blocks of W and needs no storage.
//
// S is stored block-sparse: block row j (the blocks k >= j that share a
// point with j, the diagonal block in full) is one dense row-major strip,
// so the strips read in order are the lower triangle of S in compressed
// columns, which CHOLMOD factors in place (no triplets, no copy). Each
// block row is written by one task, summing its terms in observation
// order: no locks, and the same bits for any thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "ba/native/native_problem.h"
#include "ba/native/thread_pool.h"

namespace vantage::internal {

class SchurSystem {
 public:
  explicit SchurSystem(const NativeProblem* problem);

  // After each Jacobian evaluation: per point V, gp and diag(V). Returns
  // the largest |gp| coordinate. The camera side (gc, diag(U)) is summed by
  // the next Eliminate, in the same pass over the observations as S.
  double ComputeGradient(ThreadPool& pool);
  // The same in two parts: point chunk c (e.g. right after the evaluation
  // of its observations, while they are in cache), then the maximum once
  // every chunk is done.
  void ComputePointGradient(int chunk);
  double PointGradientMax();
  // The largest |gc| coordinate (after Eliminate).
  double camera_gradient_max() const;
  const std::vector<double>& camera_gradient() const { return gc_; }
  const std::vector<double>& point_gradient() const { return gp_; }
  const std::vector<double>& camera_diagonal() const { return diag_c_; }
  const std::vector<double>& point_diagonal() const { return diag_p_; }
  // Point i's undamped 3x3 block V (row-major).
  const double* point_information(int i) const { return &v_[9 * i]; }

  // Eliminates the points under damping dp (3 per point); with `form_s`,
  // also forms S and its right-hand side, else only the diagonal blocks of
  // S (PCG on the implicit S). The camera damping dc (reduced_size values)
  // is asked of `camera_damping` once diag(U) is known, and added. False if
  // some damped point block is not positive definite.
  using CameraDamping =
      std::function<void(const std::vector<double>& diag_u, double* dc)>;
  bool Eliminate(const double* dp, const CameraDamping& camera_damping,
                 bool form_s, ThreadPool& pool);
  // -gc + W V*^-1 gp.
  const std::vector<double>& rhs() const { return rhs_; }

  // dp from dc (after Eliminate); returns the Gauss-Newton model's
  // decrease -(g.d + |J d|^2 / 2) for the step (dc, dp), in the same pass.
  double BackSubstitute(const double* dc, double* dp, ThreadPool& pool);
  // y = S x from the strips (after Eliminate with form_s).
  void MultiplyExplicit(const double* x, double* y) const;
  // y = S x from the Jacobians, without S (after Eliminate).
  void MultiplyImplicit(const double* x, double* y, ThreadPool& pool);

  // The strips: block row j holds blocks row_cols(j) at row stride
  // row_width(j), starting at strip(j).
  int num_blocks() const { return static_cast<int>(row_base_.size()); }
  const std::vector<int>& row_cols(int j) const { return row_cols_[j]; }
  int row_width(int j) const { return row_width_[j]; }
  const double* strip(int j) const { return values_.data() + row_base_[j]; }
  double* mutable_strip(int j) { return values_.data() + row_base_[j]; }
  // Offset of block (j, row_cols(j)[n]) within a strip row.
  int col_offset(int j, int n) const { return row_koff_[j][n]; }
  // The diagonal block of row j as last formed, and its row stride.
  const double* diagonal_block(int j, int* stride) const;
  int64_t num_values() const { return static_cast<int64_t>(values_.size()); }
  const std::vector<double>& values() const { return values_; }
  // Bytes S takes when formed.
  int64_t s_bytes() const { return s_values_ * 8; }
  // Number of nonzero blocks above or on the diagonal.
  int64_t num_s_blocks() const { return num_s_blocks_; }
  // Floating-point work of forming S once, and of one implicit product.
  double form_flops() const { return form_flops_; }
  double implicit_product_flops() const;

  const NativeProblem& problem() const { return *problem_; }

 private:
  template <int kC>
  void FormRowRange(int j, int64_t begin, int64_t end, double* out, int width,
                    const int32_t* pos, bool with_gradient);
  template <int kC>
  void FormRows(bool form_s, ThreadPool& pool);
  template <int kC>
  void FormByPoints(bool form_s, ThreadPool& pool);
  // Runs setup(r, j) for the rows j of each group, then body(r, j, begin,
  // end) over their row entries one tile of points at a time, then
  // finish(r, j); groups are the pool's tasks.
  template <typename Setup, typename Body, typename Finish>
  void WalkRowsByTiles(ThreadPool& pool, const Setup& setup, const Body& body,
                       const Finish& finish) const;

  const NativeProblem* problem_;
  std::vector<double> v_;       // 9 per point: V (undamped)
  std::vector<double> v_inv_;   // 9 per point: (V + Dp)^-1
  std::vector<double> gp_;      // 3 per point
  std::vector<double> diag_p_;  // 3 per point: diag(V)
  std::vector<double> gc_;      // per reduced coordinate
  std::vector<double> diag_c_;
  std::vector<double> p_;  // 8 per observation: J_p V*^-1 (2x3), q (2)
  std::vector<double> rhs_;
  std::vector<double> values_;  // the strips
  std::vector<int64_t> row_base_;
  std::vector<int> row_width_;
  std::vector<std::vector<int>> row_cols_;
  std::vector<std::vector<int>> row_koff_;
  std::vector<int> row_order_;       // rows by decreasing work, for balance
  std::vector<double> diag_values_;  // diagonal blocks, when S is not formed
  std::vector<int64_t> diag_base_;
  bool formed_s_ = false;
  std::vector<std::vector<int>> groups_;  // rows formed by one task
  std::vector<uint64_t> tile_obs_;        // first observation of each tile
  std::vector<int32_t> block_offset_;     // (j, k) -> offset in strip row j
  std::vector<int> partition_begin_;      // first point of each partition
  std::vector<double> partition_values_;  // their copies
  int64_t diag_total_ = 0;
  std::vector<double> dc_;  // the damping last eliminated
  bool camera_gradient_stale_ = true;
  int64_t s_values_ = 0;
  int64_t num_s_blocks_ = 0;
  double form_flops_ = 0;
  std::vector<double> point_t_;    // 3 per point, implicit products
  std::vector<double> chunk_sum_;  // per point chunk
  std::vector<double> chunk_max_;
  std::vector<double> chunk_sum2_;
};

}  // namespace vantage::internal
