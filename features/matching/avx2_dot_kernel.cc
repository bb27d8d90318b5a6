#include "features/matching/avx2_dot_kernel.h"

#include <immintrin.h>

#include <algorithm>
#include <cstdlib>

namespace vantage {
namespace matcher_internal {
namespace {

constexpr int kDims = 128;
constexpr int kWidth = PackedCandidates::kPanelWidth;
constexpr int kQueriesPerTile = 4;
// Panels per chunk: 16 x 12 KB stay in L2 while every query tile of the
// block passes over them.
constexpr int kPanelsPerChunk = 16;

// One tile: NQ queries against one panel of 24 candidates, 3 NQ
// accumulators of 8 lanes (12 of the 16 ymm registers for NQ = 4).
template <int NQ>
__attribute__((target("avx2,fma"))) void Tile(const float* queries,
                                              const float* panel, float* out,
                                              int ld) {
  __m256 acc[NQ][3];
  for (int q = 0; q < NQ; ++q) {
    for (int t = 0; t < 3; ++t) acc[q][t] = _mm256_setzero_ps();
  }
  for (int k = 0; k < kDims; ++k) {
    const float* b = panel + k * kWidth;
    const __m256 b0 = _mm256_loadu_ps(b);
    const __m256 b1 = _mm256_loadu_ps(b + 8);
    const __m256 b2 = _mm256_loadu_ps(b + 16);
    for (int q = 0; q < NQ; ++q) {
      const __m256 a = _mm256_broadcast_ss(queries + q * kDims + k);
      acc[q][0] = _mm256_fmadd_ps(a, b0, acc[q][0]);
      acc[q][1] = _mm256_fmadd_ps(a, b1, acc[q][1]);
      acc[q][2] = _mm256_fmadd_ps(a, b2, acc[q][2]);
    }
  }
  for (int q = 0; q < NQ; ++q) {
    for (int t = 0; t < 3; ++t) {
      _mm256_storeu_ps(out + q * ld + t * 8, acc[q][t]);
    }
  }
}

__attribute__((target("avx2,fma"))) void TileOfAny(int nq, const float* queries,
                                                   const float* panel,
                                                   float* out, int ld) {
  switch (nq) {
    case 4:
      return Tile<4>(queries, panel, out, ld);
    case 3:
      return Tile<3>(queries, panel, out, ld);
    case 2:
      return Tile<2>(queries, panel, out, ld);
    default:
      return Tile<1>(queries, panel, out, ld);
  }
}

}  // namespace

bool Avx2DotKernelAvailable() {
  // VANTAGE_NO_AVX2=1 forces Eigen's product (to compare the two).
  static const bool available = __builtin_cpu_supports("avx2") &&
                                __builtin_cpu_supports("fma") &&
                                std::getenv("VANTAGE_NO_AVX2") == nullptr;
  return available;
}

PackedCandidates::PackedCandidates(const float* rows, int count)
    : count_(count),
      num_panels_((count + kWidth - 1) / kWidth),
      data_(static_cast<size_t>(num_panels_) * kWidth * kDims, 0.0f) {
  for (int j = 0; j < count; ++j) {
    float* panel =
        data_.data() + static_cast<size_t>(j / kWidth) * kWidth * kDims;
    const float* row = rows + static_cast<size_t>(j) * kDims;
    for (int k = 0; k < kDims; ++k) panel[k * kWidth + j % kWidth] = row[k];
  }
}

__attribute__((target("avx2,fma"))) void Avx2Dots(const float* queries,
                                                  int num_queries,
                                                  const PackedCandidates& b,
                                                  float* dots, int ld) {
  for (int p0 = 0; p0 < b.num_panels(); p0 += kPanelsPerChunk) {
    const int p1 = std::min(p0 + kPanelsPerChunk, b.num_panels());
    for (int q = 0; q < num_queries; q += kQueriesPerTile) {
      const int nq = std::min(kQueriesPerTile, num_queries - q);
      const float* tile_queries = queries + static_cast<size_t>(q) * kDims;
      for (int p = p0; p < p1; ++p) {
        TileOfAny(nq, tile_queries, b.panel(p),
                  dots + static_cast<size_t>(q) * ld + p * kWidth, ld);
      }
    }
  }
}

}  // namespace matcher_internal
}  // namespace vantage
