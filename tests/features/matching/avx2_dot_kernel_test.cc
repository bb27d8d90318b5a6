#if defined(__GNUC__) && !defined(__clang__)
// GCC 12 reports a false -Waggressive-loop-optimizations in Eigen 3.4's
// product below (as in features/matching/gemm_matcher.cc).
#pragma GCC diagnostic ignored "-Waggressive-loop-optimizations"
#endif

#include "features/matching/avx2_dot_kernel.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>

namespace vantage {
namespace matcher_internal {
namespace {

using Rows = Eigen::Matrix<float, Eigen::Dynamic, 128, Eigen::RowMajor>;

Rows RandomDescriptors(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  Rows rows(count, 128);
  for (int i = 0; i < count; ++i) {
    for (int k = 0; k < 128; ++k) rows(i, k) = static_cast<float>(byte(rng));
  }
  return rows;
}

TEST(PackedCandidates, PanelsHoldEntryKOfEachCandidateTogether) {
  const Rows b = RandomDescriptors(30, 1);
  const PackedCandidates packed(b.data(), 30);
  ASSERT_EQ(packed.num_panels(), 2);
  ASSERT_EQ(packed.padded_count(), 48);
  EXPECT_EQ(packed.panel(0)[5 * 24 + 3], b(3, 5));
  EXPECT_EQ(packed.panel(1)[127 * 24 + 5], b(29, 127));
  EXPECT_EQ(packed.panel(1)[0 * 24 + 6], 0.0f);  // padding
}

// Sizes that are not multiples of the tile (4 queries, 24 candidates) nor
// of the 16-panel chunk; products of the largest entries (255 * 255 * 128)
// must stay exact.
TEST(Avx2Dots, BitIdenticalToEigenProduct) {
  if (!Avx2DotKernelAvailable()) {
    GTEST_SKIP() << "this CPU has no AVX2/FMA (or VANTAGE_NO_AVX2 is set)";
  }
  for (const auto& [num_candidates, num_queries] :
       {std::pair<int, int>{1, 1}, {23, 5}, {24, 4}, {401, 11}, {777, 130}}) {
    Rows b = RandomDescriptors(num_candidates, 7 + num_candidates);
    b.row(0).setConstant(255);
    Rows a = RandomDescriptors(num_queries, 3 + num_queries);
    a.row(0).setConstant(255);
    const PackedCandidates packed(b.data(), num_candidates);
    const int ld = packed.padded_count() + 3;
    Eigen::MatrixXf dots = Eigen::MatrixXf::Constant(ld, num_queries, -1);
    Avx2Dots(a.data(), num_queries, packed, dots.data(), ld);
    const Eigen::MatrixXf expected = b * a.transpose();
    ASSERT_EQ(dots(0, 0), 255.0f * 255.0f * 128.0f);
    for (int c = 0; c < num_queries; ++c) {
      for (int j = 0; j < num_candidates; ++j) {
        ASSERT_EQ(dots(j, c), expected(j, c))
            << "query " << c << " candidate " << j << " of " << num_candidates;
      }
      for (int j = num_candidates; j < packed.padded_count(); ++j) {
        ASSERT_EQ(dots(j, c), 0.0f);  // padding
      }
      ASSERT_EQ(dots(ld - 1, c), -1.0f);  // nothing written past the panels
    }
  }
}

}  // namespace
}  // namespace matcher_internal
}  // namespace vantage
