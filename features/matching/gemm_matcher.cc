// Exact nearest neighbours by brute force written as a matrix product:
// |a - b|^2 = |a|^2 + |b|^2 - 2 a.b, with a.b from the AVX2 kernel when the
// CPU has it (avx2_dot_kernel.h) or Eigen's float GEMM, over a block of
// query rows at a time so memory stays at a few MB per thread.
//
// Exactness: descriptors are integers 0..255, so every partial sum of a.b is
// an integer below 128 * 255^2 < 2^24 and float represents it exactly; the
// distances are therefore exact and independent of Eigen's summation order,
// blocking or thread count, which makes the matches deterministic.
#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 reports a false -Waggressive-loop-optimizations in Eigen 3.4's
// matrix-vector fallback of the product below (a known Eigen/GCC issue).
#pragma GCC diagnostic ignored "-Waggressive-loop-optimizations"
#endif

#include <Eigen/Core>
#include <algorithm>
#include <stdexcept>

#include "features/matching/avx2_dot_kernel.h"
#include "features/matching/matcher_internal.h"
#include "pipeline/base/parallel_for.h"

namespace vantage {
namespace matcher_internal {
namespace {

using FloatDescriptors =
    Eigen::Matrix<float, Eigen::Dynamic, 128, Eigen::RowMajor>;

class BruteForceDescriptors : public PreparedDescriptors {
 public:
  explicit BruteForceDescriptors(const Descriptors& descriptors)
      : values_(descriptors.cast<float>()),
        squared_norms_(values_.rowwise().squaredNorm()) {
    if (Avx2DotKernelAvailable()) {
      packed_ =
          PackedCandidates(values_.data(), static_cast<int>(values_.rows()));
    }
  }
  size_t size() const override { return values_.rows(); }
  MatcherBackend backend() const override {
    return MatcherBackend::kBruteForce;
  }
  const FloatDescriptors& values() const { return values_; }
  const Eigen::VectorXf& squared_norms() const { return squared_norms_; }
  // Null when the CPU lacks AVX2: Eigen's product is used then.
  const PackedCandidates* packed() const {
    return packed_.count() > 0 ? &packed_ : nullptr;
  }

 private:
  FloatDescriptors values_;
  Eigen::VectorXf squared_norms_;
  PackedCandidates packed_;
};

// Target size of one block of the distance matrix, in floats (~8 MB).
constexpr int kBlockFloats = 2 << 20;

// Best query (row of a) for each candidate (row of b) seen by one thread.
struct ReverseBest {
  std::vector<float> sq;
  std::vector<int> idx;
};

// Candidate j's best query so far, updated with query i's squared
// distances `sq` (b_norms - 2 a.b, without |a_i|^2). The blend is written
// as arithmetic so that GCC vectorises the loop.
void UpdateReverse(const float* __restrict sq, float a_norm, int nb, int i,
                   float* __restrict rev_sq, int* __restrict rev_idx) {
  for (int j = 0; j < nb; ++j) {
    const float d = a_norm + sq[j];
    const int better = d < rev_sq[j];
    rev_idx[j] = better * i + (1 - better) * rev_idx[j];
    rev_sq[j] = better ? d : rev_sq[j];
  }
}

// The two nearest candidates of query i from its column of dot products,
// and (if `rev` is given) each candidate's best query so far. Eigen's
// minCoeff() is vectorised, its index search is not: so take the minimum,
// find its first (lowest) index, blank it and take the minimum again.
// An exact tie for the best leaves second == best, which fails the ratio
// test as an ambiguous match should.
NearestTwo ScanColumn(const float* dots, float a_norm,
                      const Eigen::VectorXf& b_norms, int i,
                      Eigen::VectorXf* buffer, ReverseBest* rev) {
  const int nb = static_cast<int>(b_norms.size());
  Eigen::VectorXf& sq = *buffer;
  sq = b_norms - 2.0f * Eigen::Map<const Eigen::VectorXf>(dots, nb);
  if (rev != nullptr) {
    UpdateReverse(sq.data(), a_norm, nb, i, rev->sq.data(), rev->idx.data());
  }
  NearestTwo nearest;
  const float best = sq.minCoeff();
  int j = 0;
  while (sq[j] != best) ++j;
  nearest.best = j;
  nearest.best_sq = a_norm + best;
  if (nb > 1) {
    sq[j] = kNoDistance;
    nearest.second_sq = a_norm + sq.minCoeff();
  }
  return nearest;
}

}  // namespace

std::unique_ptr<PreparedDescriptors> PrepareBruteForce(
    const Descriptors& descriptors) {
  return std::make_unique<BruteForceDescriptors>(descriptors);
}

void BruteForceNeighbors(const PreparedDescriptors& a_base,
                         const PreparedDescriptors& b_base, bool want_reverse,
                         int num_threads, std::vector<NearestTwo>* forward,
                         std::vector<int>* reverse_best) {
  const auto* a = dynamic_cast<const BruteForceDescriptors*>(&a_base);
  const auto* b = dynamic_cast<const BruteForceDescriptors*>(&b_base);
  if (a == nullptr || b == nullptr) {
    throw std::invalid_argument("BruteForceNeighbors: wrong descriptor type");
  }
  const int na = static_cast<int>(a->size());
  const int nb = static_cast<int>(b->size());
  const int block_rows = std::clamp(kBlockFloats / std::max(nb, 1), 16, 1024);
  const int num_blocks = (na + block_rows - 1) / block_rows;
  num_threads = std::clamp(num_threads, 1, std::max(num_blocks, 1));

  forward->assign(na, NearestTwo());
  std::vector<ReverseBest> reverse(num_threads);
  const Eigen::VectorXf& a_norms = a->squared_norms();
  const Eigen::VectorXf& b_norms = b->squared_norms();

  // One job per thread, job t keeping its own reverse[t]: ParallelFor over
  // num_threads jobs runs each exactly once.
  ParallelFor(num_threads, num_threads, [&](int t) {
    ReverseBest& rev = reverse[t];
    if (want_reverse) {
      rev.sq.assign(nb, kNoDistance);
      rev.idx.assign(nb, -1);
    }
    // Column c of `dots` is query row r0 + c against every candidate, so
    // both scans below walk memory contiguously. The AVX2 kernel writes
    // padded columns (zeros past nb, never read).
    const PackedCandidates* packed = b->packed();
    const int ld = packed != nullptr ? packed->padded_count() : nb;
    Eigen::MatrixXf dots(ld, block_rows);
    Eigen::VectorXf buffer(nb);
    // Blocks are dealt round-robin; each thread sees its queries in
    // increasing order, so a strict "<" keeps the lowest index on ties.
    for (int block = t; block < num_blocks; block += num_threads) {
      const int r0 = block * block_rows;
      const int rows = std::min(block_rows, na - r0);
      if (packed != nullptr) {
        Avx2Dots(a->values().row(r0).data(), rows, *packed, dots.data(), ld);
      } else {
        dots.leftCols(rows).noalias() =
            b->values() * a->values().middleRows(r0, rows).transpose();
      }
      for (int c = 0; c < rows; ++c) {
        const int i = r0 + c;
        (*forward)[i] = ScanColumn(dots.col(c).data(), a_norms[i], b_norms, i,
                                   &buffer, want_reverse ? &rev : nullptr);
      }
    }
  });

  if (!want_reverse) return;
  // Merge the threads' reverse bests: smaller distance wins, ties go to the
  // lower query index, as a single thread would decide.
  reverse_best->assign(nb, -1);
  for (int j = 0; j < nb; ++j) {
    float best_sq = kNoDistance;
    int best = -1;
    for (const ReverseBest& rev : reverse) {
      if (rev.idx[j] < 0) continue;
      if (rev.sq[j] < best_sq || (rev.sq[j] == best_sq && rev.idx[j] < best)) {
        best_sq = rev.sq[j];
        best = rev.idx[j];
      }
    }
    (*reverse_best)[j] = best;
  }
}

}  // namespace matcher_internal
}  // namespace vantage
