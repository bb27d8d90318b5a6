// Internal to ba/native: Cholesky factorisation A = L L^T of a dense
// symmetric positive definite matrix, for the dense reduced camera system.
// Eigen's LLT, compiled for baseline x86-64, runs on one thread with SSE2;
// compiling Eigen with AVX2 in one file would break the one-definition rule,
// so this is a blocked right-looking Cholesky whose trailing update (the
// n^3/3 flops) is our own kernel: AVX2+FMA where the CPU has them (chosen
// once at start-up, as schur_kernels does), portable loops elsewhere, split
// between the threads by output tiles. Every element is computed by the
// same operations in the same order whichever thread computes it, so the
// factor is bit-identical for any thread count (one kernel; the AVX2 and
// portable kernels round differently).
#pragma once

#include <cstdint>
#include <vector>

#include "ba/native/thread_pool.h"

namespace vantage::internal {

enum class CholeskyKernel { kPortable, kAvx2Fma };

bool CpuHasAvx2Fma();
CholeskyKernel FastestCholeskyKernel();  // kAvx2Fma where the CPU has both

class DenseCholesky {
 public:
  // Work space for n x n matrices, allocated once (none in Factor).
  explicit DenseCholesky(int n,
                         CholeskyKernel kernel = FastestCholeskyKernel());

  // Replaces the lower triangle of the column-major n x n matrix `a`
  // (leading dimension n) by L; the strict upper triangle is neither read
  // nor written. False on a pivot that is not positive (or not finite), as
  // Eigen's LLT: `a` is then partly overwritten.
  bool Factor(double* a, ThreadPool& pool);

  // x = (L L^T)^-1 x, with L as Factor left it.
  void Solve(const double* l, double* x) const;

 private:
  void SolvePanelRows(double* a, int k0, int k1, int64_t task);
  void UpdateTrailingColumns(double* a, int k0, int k1, int64_t task) const;

  int n_;
  CholeskyKernel kernel_;
  // The current panel L[k1:n, k0:k1], packed twice for the kernel: strips
  // of 8 rows (one pair of AVX2 registers) and of 6 rows (broadcasts).
  std::vector<double> rows8_, rows6_;
  std::vector<double> diagonal_rows_;  // L[k0:k1, k0:k1] by rows
};

}  // namespace vantage::internal
