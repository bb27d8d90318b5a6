#include "ba/native/schur_kernels.h"

#include <immintrin.h>

namespace vantage::internal {

namespace {

// Plain loops, for a block of kN x kN.
template <int kN>
void AddJtNJPortable(double* __restrict block, int64_t stride,
                     const double* __restrict ja, const double* __restrict n,
                     const double* __restrict jb) {
  for (int r = 0; r < kN; ++r) {
    const double t0 = ja[r] * n[0] + ja[kN + r] * n[2];
    const double t1 = ja[r] * n[1] + ja[kN + r] * n[3];
    double* __restrict row = block + r * stride;
    for (int c = 0; c < kN; ++c) row[c] += t0 * jb[c] + t1 * jb[kN + c];
  }
}

// BAL cameras with AVX2 and FMA: a block row is 4 + 4 + 1 values.
__attribute__((target("avx2,fma"))) void AddJtNJ9Avx2(
    double* __restrict block, int64_t stride, const double* __restrict ja,
    const double* __restrict n, const double* __restrict jb) {
  alignas(32) double t0[12], t1[12];
  const __m256d n0 = _mm256_set1_pd(n[0]), n1 = _mm256_set1_pd(n[1]);
  const __m256d n2 = _mm256_set1_pd(n[2]), n3 = _mm256_set1_pd(n[3]);
  for (int c = 0; c < 8; c += 4) {
    const __m256d a0 = _mm256_loadu_pd(ja + c);
    const __m256d a1 = _mm256_loadu_pd(ja + 9 + c);
    _mm256_store_pd(t0 + c, _mm256_fmadd_pd(a1, n2, _mm256_mul_pd(a0, n0)));
    _mm256_store_pd(t1 + c, _mm256_fmadd_pd(a1, n3, _mm256_mul_pd(a0, n1)));
  }
  t0[8] = ja[8] * n[0] + ja[17] * n[2];
  t1[8] = ja[8] * n[1] + ja[17] * n[3];
  const __m256d b0a = _mm256_loadu_pd(jb), b0b = _mm256_loadu_pd(jb + 4);
  const __m256d b1a = _mm256_loadu_pd(jb + 9), b1b = _mm256_loadu_pd(jb + 13);
  const double b08 = jb[8], b18 = jb[17];
  for (int r = 0; r < 9; ++r) {
    double* row = block + r * stride;
    const __m256d s0 = _mm256_broadcast_sd(t0 + r);
    const __m256d s1 = _mm256_broadcast_sd(t1 + r);
    __m256d x = _mm256_loadu_pd(row);
    x = _mm256_fmadd_pd(s0, b0a, x);
    _mm256_storeu_pd(row, _mm256_fmadd_pd(s1, b1a, x));
    __m256d y = _mm256_loadu_pd(row + 4);
    y = _mm256_fmadd_pd(s0, b0b, y);
    _mm256_storeu_pd(row + 4, _mm256_fmadd_pd(s1, b1b, y));
    row[8] += t0[r] * b08 + t1[r] * b18;
  }
}

// Poses with AVX2 and FMA: a block row is 4 + 2 values.
__attribute__((target("avx2,fma"))) void AddJtNJ6Avx2(
    double* __restrict block, int64_t stride, const double* __restrict ja,
    const double* __restrict n, const double* __restrict jb) {
  const __m256d b0a = _mm256_loadu_pd(jb), b1a = _mm256_loadu_pd(jb + 6);
  const __m128d b0b = _mm_loadu_pd(jb + 4), b1b = _mm_loadu_pd(jb + 10);
  for (int r = 0; r < 6; ++r) {
    const double t0 = ja[r] * n[0] + ja[6 + r] * n[2];
    const double t1 = ja[r] * n[1] + ja[6 + r] * n[3];
    double* row = block + r * stride;
    const __m256d s0 = _mm256_set1_pd(t0), s1 = _mm256_set1_pd(t1);
    __m256d x = _mm256_loadu_pd(row);
    x = _mm256_fmadd_pd(s0, b0a, x);
    _mm256_storeu_pd(row, _mm256_fmadd_pd(s1, b1a, x));
    const __m128d h0 = _mm_set1_pd(t0), h1 = _mm_set1_pd(t1);
    __m128d y = _mm_loadu_pd(row + 4);
    y = _mm_fmadd_pd(h0, b0b, y);
    _mm_storeu_pd(row + 4, _mm_fmadd_pd(h1, b1b, y));
  }
}

using Kernel = void (*)(double*, int64_t, const double*, const double*,
                        const double*);

bool HasAvx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

const bool kAvx2 = HasAvx2();
const Kernel kKernel9 = kAvx2 ? AddJtNJ9Avx2 : AddJtNJPortable<9>;
const Kernel kKernel6 = kAvx2 ? AddJtNJ6Avx2 : AddJtNJPortable<6>;

}  // namespace

void AddJtNJ9(double* block, int64_t stride, const double* ja, const double* n,
              const double* jb) {
  kKernel9(block, stride, ja, n, jb);
}

void AddJtNJ6(double* block, int64_t stride, const double* ja, const double* n,
              const double* jb) {
  kKernel6(block, stride, ja, n, jb);
}

}  // namespace vantage::internal
