// Internal to ba/native: forming the reduced camera system once the points
// are eliminated (SchurSystem::Eliminate's main pass):
//   S   = U - W (V + Dp)^-1 W^T          (undamped U; the caller damps it)
//   rhs = -gc + W (V + Dp)^-1 gp
// without W: for observations a, b of one point, W V*^-1 W^T adds
// J_ca^T N J_cb to block (j, k), with the 2x2 middle N = [a == b] I - P_a
// J_pb^T and P_a = J_pa V*^-1 (so that U's J_ca^T J_ca is the a == b term).
// The camera gradient gc and diag(U) can be summed in the same pass.
// Work is shared between the pool's tasks as the SchurSchedule says; every
// sum is taken in a fixed order, so the bits do not depend on the threads.
#pragma once

#include <cstdint>
#include <vector>

#include "ba/native/native_problem.h"
#include "ba/native/schur_pattern.h"
#include "ba/native/schur_schedule.h"
#include "ba/native/thread_pool.h"

namespace vantage::internal {

// What the point elimination leaves per observation for forming S:
// P = J_p (V + Dp)^-1 (2x3, row-major), then q = P gp (2).
constexpr int kPValues = 2 * 3 + 2;
constexpr int kQOffset = 2 * 3;

class SchurFormer {
 public:
  // What a pass writes, each over the reduced system (and S's storage).
  struct Output {
    double* s;         // the strips of S, or S's diagonal blocks alone
    double* rhs;       // -gc + W V*^-1 gp
    double* gradient;  // gc = J_c^T r (with_gradient only)
    double* diag_u;    // diag(U) (with_gradient only)
  };

  SchurFormer(const NativeProblem& problem, const SchurPattern& pattern,
              const SchurSchedule& schedule);

  // `p` holds kPValues per observation (P, then q). With `form_s`, forms S (the
  // strips, at pattern.row_base) and rhs, else only S's diagonal blocks (at
  // pattern.diagonal_base: PCG on the implicit S) and rhs.
  void Form(const double* p, bool form_s, bool with_gradient, const Output& out,
            ThreadPool& pool);

 private:
  struct Pass {
    const double* p;
    bool form_s;
    bool with_gradient;
    Output out;
  };
  template <int kC>
  void FormRows(const Pass& pass, ThreadPool& pool);
  template <int kC>
  void FormRowRange(const Pass& pass, int j, int64_t begin, int64_t end,
                    double* strip, int width, const int32_t* pos);
  template <int kC>
  void FormByPoints(const Pass& pass, ThreadPool& pool);
  // Runs setup(r, j) for the rows j of each group, then body(r, j, begin,
  // end) over their row entries one tile of points at a time, then
  // finish(r, j); groups are the pool's tasks.
  template <typename Setup, typename Body, typename Finish>
  void WalkRowsByTiles(ThreadPool& pool, const Setup& setup, const Body& body,
                       const Finish& finish) const;

  const NativeProblem& problem_;
  const SchurPattern& pattern_;
  const SchurSchedule& schedule_;
  std::vector<double> partition_values_;  // by points: the copies
};

}  // namespace vantage::internal
