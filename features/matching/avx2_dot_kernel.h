// Descriptor dot products for the brute-force matcher with AVX2 + FMA,
// chosen at run time (the build stays portable: no -march flags).
//
// Eigen, built for baseline x86-64, multiplies with 4-wide SSE2 and no
// fused multiply-add; on a CPU with AVX2 this kernel does 8-wide FMAs
// in a register-blocked tile (4 queries x 24 candidates) over candidates
// packed k-major in panels, about twice the throughput. Descriptor entries
// are integers below 256, so every partial sum is an integer below 2^24
// and exact in float: both paths give bit-identical products, and the
// matches do not depend on which path ran.
#pragma once

#include <cstddef>
#include <vector>

namespace vantage {
namespace matcher_internal {

// True when the CPU runs AVX2 and FMA (checked once).
bool Avx2DotKernelAvailable();

// Candidates (rows of 128 floats) repacked for the kernel: panel p holds
// candidates 24 p .. 24 p + 23, stored as 128 groups of 24 floats (entry k
// of each candidate together); the last panel is padded with zeros.
class PackedCandidates {
 public:
  static constexpr int kPanelWidth = 24;

  PackedCandidates() = default;
  PackedCandidates(const float* rows, int count);
  int count() const { return count_; }
  int padded_count() const { return num_panels_ * kPanelWidth; }
  int num_panels() const { return num_panels_; }
  const float* panel(int p) const {
    return data_.data() + static_cast<size_t>(p) * kPanelWidth * 128;
  }

 private:
  int count_ = 0;
  int num_panels_ = 0;
  std::vector<float> data_;
};

// dots[c * ld + j] = query c . candidate j, for the `num_queries` queries
// (rows of 128 floats at `queries`) and every padded candidate j <
// b.padded_count() (padding gives 0); ld >= b.padded_count(). Call only
// when Avx2DotKernelAvailable().
void Avx2Dots(const float* queries, int num_queries, const PackedCandidates& b,
              float* dots, int ld);

}  // namespace matcher_internal
}  // namespace vantage
