// Internal to ba/native: the damped normal equations of a NativeProblem
// with the points eliminated, block by block (the Schur complement):
//
//   [U + Dc   W    ] [dc]   [-gc]      S = U + Dc - W (V + Dp)^-1 W^T
//   [W^T      V + Dp] [dp] = [-gp]  =>  S dc = -gc + W (V + Dp)^-1 gp
//                                       dp = (V + Dp)^-1 (-gp - W^T dc)
//
// exactly (not an approximation): S is the normal matrix of the cameras
// once each point's 3x3 block is solved for. This class holds the points'
// side (V, gp and (V + Dp)^-1 per point), the formed system (S, its
// right-hand side, the camera gradient) and the back-substitution; where
// S's blocks are is SchurPattern's, how the threads form them is
// SchurSchedule's and SchurFormer's, products with S are schur_product.h's.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "ba/native/native_problem.h"
#include "ba/native/schur_former.h"
#include "ba/native/schur_pattern.h"
#include "ba/native/schur_schedule.h"
#include "ba/native/thread_pool.h"

namespace vantage::internal {

class SchurSystem {
 public:
  explicit SchurSystem(const NativeProblem* problem);
  // The former holds references to the pattern and the schedule.
  SchurSystem(const SchurSystem&) = delete;
  SchurSystem& operator=(const SchurSystem&) = delete;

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
  // After Eliminate: point i's (V + Dp)^-1 (3x3, row-major), and the
  // camera damping Dc.
  const double* point_inverse(int i) const { return &v_inv_[9 * i]; }
  const std::vector<double>& camera_damping() const { return dc_; }

  // dp from dc (after Eliminate); returns the Gauss-Newton model's
  // decrease -(g.d + |J d|^2 / 2) for the step (dc, dp), in the same pass.
  double BackSubstitute(const double* dc, double* dp, ThreadPool& pool);

  const SchurPattern& pattern() const { return pattern_; }
  const SchurSchedule& schedule() const { return schedule_; }
  // S as last formed: block row j's strip (see SchurPattern), and all of
  // them in order.
  const double* strip(int j) const {
    return values_.data() + pattern_.row_base(j);
  }
  const std::vector<double>& values() const { return values_; }
  // The diagonal block of row j as last formed, and its row stride.
  const double* diagonal_block(int j, int* stride) const;
  // Bytes S takes when formed.
  int64_t s_bytes() const { return pattern_.num_values() * 8; }

  const NativeProblem& problem() const { return *problem_; }

 private:
  const NativeProblem* problem_;
  SchurPattern pattern_;
  SchurSchedule schedule_;
  SchurFormer former_;
  std::vector<double> v_;       // 9 per point: V (undamped)
  std::vector<double> v_inv_;   // 9 per point: (V + Dp)^-1
  std::vector<double> gp_;      // 3 per point
  std::vector<double> diag_p_;  // 3 per point: diag(V)
  std::vector<double> gc_;      // per reduced coordinate
  std::vector<double> diag_c_;
  std::vector<double> p_;  // kPValues per observation: P, q
  std::vector<double> rhs_;
  std::vector<double> values_;       // the strips
  std::vector<double> diag_values_;  // diagonal blocks, when S is not formed
  bool formed_s_ = false;
  std::vector<double> dc_;  // the damping last eliminated
  bool camera_gradient_stale_ = true;
  std::vector<double> chunk_sum_;  // per point chunk
  std::vector<double> chunk_max_;
  std::vector<double> chunk_sum2_;
};

}  // namespace vantage::internal
