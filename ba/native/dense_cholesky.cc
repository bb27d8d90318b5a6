#include "ba/native/dense_cholesky.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>

namespace vantage::internal {

namespace {

// Columns per step: the panel solve and the diagonal factorisation (the
// parts not done by the fast kernel) cost ~1.5 * kBlock / n of the flops,
// 5% at n = 1,800; a shorter kernel loop would pay more for loading and
// storing its tile.
constexpr int kBlock = 64;
constexpr int kTileRows = 8;  // two AVX2 registers of a column of the tile
constexpr int kTileCols = 6;  // 12 accumulators + 3 operands of 16 registers
// Rows (panel solve) or columns (trailing update) per task: a multiple of
// both tile sizes, so every packed strip belongs to one task; 48 x kBlock
// doubles (24 KiB) stay in the L1 cache.
constexpr int kTaskSpan = 48;
constexpr int kStripsPerSolve = 3;  // 24 rows: kTaskSpan is two of them

// c (8 x 6, column-major, leading dimension ldc) -= a8 b6^T over kb
// columns: a8 holds 8 rows and b6 6 rows of the panel, column by column.
using TileKernel = void (*)(const double* a8, const double* b6, int kb,
                            double* c, int64_t ldc);

void SubtractTilePortable(const double* __restrict a8,
                          const double* __restrict b6, int kb,
                          double* __restrict c, int64_t ldc) {
  double acc[kTileCols][kTileRows] = {};
  for (int p = 0; p < kb; ++p) {
    for (int j = 0; j < kTileCols; ++j) {
      for (int i = 0; i < kTileRows; ++i) {
        acc[j][i] += a8[p * kTileRows + i] * b6[p * kTileCols + j];
      }
    }
  }
  for (int j = 0; j < kTileCols; ++j) {
    for (int i = 0; i < kTileRows; ++i) c[j * ldc + i] -= acc[j][i];
  }
}

// Twelve named accumulators: kept in registers (GCC spills an array of
// them to the stack on every iteration).
__attribute__((target("avx2,fma"))) void SubtractTileAvx2(
    const double* __restrict a8, const double* __restrict b6, int kb,
    double* __restrict c, int64_t ldc) {
  __m256d c0l = _mm256_setzero_pd(), c0h = c0l, c1l = c0l, c1h = c0l, c2l = c0l,
          c2h = c0l, c3l = c0l, c3h = c0l, c4l = c0l, c4h = c0l, c5l = c0l,
          c5h = c0l;
  for (int p = 0; p < kb; ++p, a8 += kTileRows, b6 += kTileCols) {
    const __m256d lo = _mm256_loadu_pd(a8), hi = _mm256_loadu_pd(a8 + 4);
    __m256d b = _mm256_broadcast_sd(b6);
    c0l = _mm256_fmadd_pd(lo, b, c0l);
    c0h = _mm256_fmadd_pd(hi, b, c0h);
    b = _mm256_broadcast_sd(b6 + 1);
    c1l = _mm256_fmadd_pd(lo, b, c1l);
    c1h = _mm256_fmadd_pd(hi, b, c1h);
    b = _mm256_broadcast_sd(b6 + 2);
    c2l = _mm256_fmadd_pd(lo, b, c2l);
    c2h = _mm256_fmadd_pd(hi, b, c2h);
    b = _mm256_broadcast_sd(b6 + 3);
    c3l = _mm256_fmadd_pd(lo, b, c3l);
    c3h = _mm256_fmadd_pd(hi, b, c3h);
    b = _mm256_broadcast_sd(b6 + 4);
    c4l = _mm256_fmadd_pd(lo, b, c4l);
    c4h = _mm256_fmadd_pd(hi, b, c4h);
    b = _mm256_broadcast_sd(b6 + 5);
    c5l = _mm256_fmadd_pd(lo, b, c5l);
    c5h = _mm256_fmadd_pd(hi, b, c5h);
  }
  const __m256d acc[kTileCols][2] = {{c0l, c0h}, {c1l, c1h}, {c2l, c2h},
                                     {c3l, c3h}, {c4l, c4h}, {c5l, c5h}};
  for (int j = 0; j < kTileCols; ++j) {
    double* col = c + j * ldc;
    _mm256_storeu_pd(col, _mm256_sub_pd(_mm256_loadu_pd(col), acc[j][0]));
    _mm256_storeu_pd(col + 4,
                     _mm256_sub_pd(_mm256_loadu_pd(col + 4), acc[j][1]));
  }
}

// Forward substitution x L^T = a (L: the factored diagonal block, rows
// contiguous) for 24 panel rows held as three consecutive packed strips of
// 8, in place: x_c = (a_c - sum_{p<c} L_cp x_p) / L_cc.
using StripSolver = void (*)(const double* l_rows, int kb, double* strips);

void SolveStripsPortable(const double* __restrict l_rows, int kb,
                         double* __restrict strips) {
  for (int g = 0; g < kStripsPerSolve; ++g) {
    double* x = strips + g * kTileRows * kb;
    for (int c = 0; c < kb; ++c) {
      for (int p = 0; p < c; ++p) {
        const double l = l_rows[c * kb + p];
        for (int r = 0; r < kTileRows; ++r) {
          x[c * kTileRows + r] -= l * x[p * kTileRows + r];
        }
      }
      for (int r = 0; r < kTileRows; ++r) {
        x[c * kTileRows + r] /= l_rows[c * kb + c];
      }
    }
  }
}

// Three strips at once: six independent FMA chains instead of two, which
// would wait on the FMA latency.
__attribute__((target("avx2,fma"))) void SolveStripsAvx2(
    const double* __restrict l_rows, int kb, double* __restrict strips) {
  double* const s0 = strips;
  double* const s1 = strips + kTileRows * kb;
  double* const s2 = strips + 2 * kTileRows * kb;
  for (int c = 0; c < kb; ++c) {
    const int o = c * kTileRows;
    __m256d x0 = _mm256_loadu_pd(s0 + o), x1 = _mm256_loadu_pd(s0 + o + 4);
    __m256d x2 = _mm256_loadu_pd(s1 + o), x3 = _mm256_loadu_pd(s1 + o + 4);
    __m256d x4 = _mm256_loadu_pd(s2 + o), x5 = _mm256_loadu_pd(s2 + o + 4);
    for (int p = 0; p < c; ++p) {
      const int q = p * kTileRows;
      const __m256d l = _mm256_broadcast_sd(l_rows + c * kb + p);
      x0 = _mm256_fnmadd_pd(l, _mm256_loadu_pd(s0 + q), x0);
      x1 = _mm256_fnmadd_pd(l, _mm256_loadu_pd(s0 + q + 4), x1);
      x2 = _mm256_fnmadd_pd(l, _mm256_loadu_pd(s1 + q), x2);
      x3 = _mm256_fnmadd_pd(l, _mm256_loadu_pd(s1 + q + 4), x3);
      x4 = _mm256_fnmadd_pd(l, _mm256_loadu_pd(s2 + q), x4);
      x5 = _mm256_fnmadd_pd(l, _mm256_loadu_pd(s2 + q + 4), x5);
    }
    const __m256d d = _mm256_set1_pd(l_rows[c * kb + c]);
    _mm256_storeu_pd(s0 + o, _mm256_div_pd(x0, d));
    _mm256_storeu_pd(s0 + o + 4, _mm256_div_pd(x1, d));
    _mm256_storeu_pd(s1 + o, _mm256_div_pd(x2, d));
    _mm256_storeu_pd(s1 + o + 4, _mm256_div_pd(x3, d));
    _mm256_storeu_pd(s2 + o, _mm256_div_pd(x4, d));
    _mm256_storeu_pd(s2 + o + 4, _mm256_div_pd(x5, d));
  }
}

bool UseAvx2(CholeskyKernel kernel) {
  return kernel == CholeskyKernel::kAvx2Fma && CpuHasAvx2Fma();
}

// The unblocked factorisation of the diagonal block a[k0:k1, k0:k1] (by
// columns, left-looking within the block).
bool FactorDiagonalBlock(double* a, int64_t n, int k0, int k1) {
  for (int j = k0; j < k1; ++j) {
    double* col = a + j * n;
    for (int p = k0; p < j; ++p) {
      const double* prev = a + p * n;
      const double l = prev[j];
      for (int i = j; i < k1; ++i) col[i] -= l * prev[i];
    }
    if (!(col[j] > 0.0)) return false;  // Eigen's LLT test (catches NaN)
    col[j] = std::sqrt(col[j]);
    for (int i = j + 1; i < k1; ++i) col[i] /= col[j];
  }
  return true;
}

int64_t NumTasks(int m) { return (m + kTaskSpan - 1) / kTaskSpan; }

}  // namespace

bool CpuHasAvx2Fma() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return has;
}

CholeskyKernel FastestCholeskyKernel() {
  return CpuHasAvx2Fma() ? CholeskyKernel::kAvx2Fma : CholeskyKernel::kPortable;
}

DenseCholesky::DenseCholesky(int n, CholeskyKernel kernel)
    : n_(n),
      kernel_(kernel),
      rows8_(static_cast<size_t>(NumTasks(n)) * kTaskSpan * kBlock),
      rows6_(rows8_.size()),
      diagonal_rows_(kBlock * kBlock) {}

// Panel rows [k1 + i0, k1 + i0 + kTaskSpan) := themselves times
// L[k0:k1, k0:k1]^-T, solved in the 8-row packing (zeros past the last row
// stay zeros), then written back and packed again by 6 rows.
void DenseCholesky::SolvePanelRows(double* a, int k0, int k1, int64_t task) {
  const int64_t n = n_;
  const int kb = k1 - k0, m = n_ - k1;
  const int i0 = static_cast<int>(task) * kTaskSpan;
  double* strips = rows8_.data() + static_cast<int64_t>(i0) * kb;
  auto packed8 = [&](int i, int p) -> double& {
    return strips[((i - i0) / kTileRows) * kTileRows * kb + p * kTileRows +
                  i % kTileRows];
  };
  for (int p = 0; p < kb; ++p) {
    const double* col = a + (k0 + p) * n + k1;
    for (int i = i0; i < i0 + kTaskSpan; ++i) {
      packed8(i, p) = i < m ? col[i] : 0.0;
    }
  }
  const StripSolver solve =
      UseAvx2(kernel_) ? SolveStripsAvx2 : SolveStripsPortable;
  for (int g = 0; g < kTaskSpan / (kStripsPerSolve * kTileRows); ++g) {
    solve(diagonal_rows_.data(), kb,
          strips + g * kStripsPerSolve * kTileRows * kb);
  }
  for (int p = 0; p < kb; ++p) {
    double* col = a + (k0 + p) * n + k1;
    for (int i = i0; i < i0 + kTaskSpan; ++i) {
      const double v = packed8(i, p);
      if (i < m) col[i] = v;
      rows6_[(i / kTileCols) * kTileCols * kb + p * kTileCols + i % kTileCols] =
          v;
    }
  }
}

// a[k1 + i, k1 + j] -= panel row i . panel row j, for i >= j and the
// columns j of this task, tile by tile (tiles that cross the diagonal or
// the last row go through a scratch tile, so the strict upper triangle and
// the memory past the matrix are never touched).
void DenseCholesky::UpdateTrailingColumns(double* a, int k0, int k1,
                                          int64_t task) const {
  const int64_t n = n_;
  const int kb = k1 - k0, m = n_ - k1;
  const TileKernel kernel =
      UseAvx2(kernel_) ? SubtractTileAvx2 : SubtractTilePortable;
  const int j0 = static_cast<int>(task) * kTaskSpan;
  const int j1 = std::min(m, j0 + kTaskSpan);
  double* trailing = a + k1 * n + k1;
  for (int r0 = j0 / kTileRows * kTileRows; r0 < m; r0 += kTileRows) {
    const double* a8 = rows8_.data() + r0 * kb;
    for (int c0 = j0; c0 < j1; c0 += kTileCols) {
      if (r0 + kTileRows - 1 < c0) continue;  // above the diagonal
      const double* b6 = rows6_.data() + c0 * kb;
      if (r0 >= c0 + kTileCols - 1 && r0 + kTileRows <= m &&
          c0 + kTileCols <= m) {
        kernel(a8, b6, kb, trailing + c0 * n + r0, n);
        continue;
      }
      double scratch[kTileCols * kTileRows] = {};
      kernel(a8, b6, kb, scratch, kTileRows);
      for (int j = c0; j < std::min(c0 + kTileCols, m); ++j) {
        for (int i = std::max(r0, j); i < std::min(r0 + kTileRows, m); ++i) {
          trailing[j * n + i] += scratch[(j - c0) * kTileRows + i - r0];
        }
      }
    }
  }
}

bool DenseCholesky::Factor(double* a, ThreadPool& pool) {
  for (int k0 = 0; k0 < n_; k0 += kBlock) {
    const int k1 = std::min(n_, k0 + kBlock);
    if (!FactorDiagonalBlock(a, n_, k0, k1)) return false;
    const int kb = k1 - k0;
    for (int c = 0; c < kb; ++c) {  // rows of L's block, for the solves
      for (int p = 0; p <= c; ++p) {
        diagonal_rows_[c * kb + p] = a[(k0 + p) * int64_t{n_} + k0 + c];
      }
    }
    const int64_t tasks = NumTasks(n_ - k1);
    pool.ParallelFor(tasks, [&](int64_t t) { SolvePanelRows(a, k0, k1, t); });
    pool.ParallelFor(tasks,
                     [&](int64_t t) { UpdateTrailingColumns(a, k0, k1, t); });
  }
  return true;
}

void DenseCholesky::Solve(const double* l, double* x) const {
  const int64_t n = n_;
  for (int j = 0; j < n_; ++j) {  // L y = x
    const double* col = l + j * n;
    x[j] /= col[j];
    for (int i = j + 1; i < n_; ++i) x[i] -= x[j] * col[i];
  }
  for (int j = n_ - 1; j >= 0; --j) {  // L^T x = y
    const double* col = l + j * n;
    double s = x[j];
    for (int i = j + 1; i < n_; ++i) s -= col[i] * x[i];
    x[j] = s / col[j];
  }
}

}  // namespace vantage::internal
