// The inverted-file search of large folders against the exact one, on
// descriptors shaped like a walk through several places: each image a
// small step from the previous one, a jump to a new place every few
// hundred, and per-image noise as large as the step, so the lists' borders
// cut through neighbourhoods.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "features/retrieval/approximate_retrieval.h"
#include "features/retrieval/image_retrieval.h"

namespace vantage {
namespace {

GlobalDescriptorMatrix WalkDescriptors(int n, int dims, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0, 1);
  auto random_unit = [&] {
    Eigen::VectorXf v(dims);
    for (int c = 0; c < dims; ++c) v[c] = normal(rng);
    return Eigen::VectorXf(v.normalized());
  };
  GlobalDescriptorMatrix rows(n, dims);
  Eigen::VectorXf place = random_unit();
  for (int r = 0; r < n; ++r) {
    if (r % 250 == 0) place = random_unit();
    place = (place + 0.4f * random_unit()).normalized();
    rows.row(r) = (place + random_unit()).normalized().transpose();
  }
  return rows;
}

TEST(InvertedFileSearch, FindsTheExactNeighboursOfAWalk) {
  const GlobalDescriptorMatrix rows = WalkDescriptors(2000, 512, 3);
  const auto exact =
      RetrieveNearestImages(rows, 10, 2, RetrievalSearch::kExact);
  const auto ivf =
      RetrieveNearestImages(rows, 10, 2, RetrievalSearch::kInvertedFile);
  ASSERT_EQ(ivf.size(), exact.size());
  for (const auto& list : ivf) {
    ASSERT_EQ(list.size(), 10u);
    for (size_t j = 1; j < list.size(); ++j) {
      EXPECT_GE(list[j - 1].similarity, list[j].similarity);
    }
  }
  // 45 lists, 8 probed: about a fifth of the folder compared per image
  // (found 0.997 of the exact neighbours when written).
  EXPECT_GE(NeighbourRecall(exact, ivf), 0.95);
  // One probed list is a real approximation: less is found, so the test
  // above measures the probing, not a search that compares everything.
  internal::InvertedFileOptions one;
  one.probes = 1;
  EXPECT_LT(NeighbourRecall(exact,
                            internal::RetrieveByInvertedFile(rows, 10, 2, one)),
            NeighbourRecall(exact, ivf));
}

TEST(InvertedFileSearch, IsTheSameOnEveryRun) {
  const GlobalDescriptorMatrix rows = WalkDescriptors(600, 256, 5);
  const auto a =
      RetrieveNearestImages(rows, 5, 2, RetrievalSearch::kInvertedFile);
  const auto b =
      RetrieveNearestImages(rows, 5, 2, RetrievalSearch::kInvertedFile);
  ASSERT_EQ(a.size(), b.size());
  for (size_t q = 0; q < a.size(); ++q) {
    ASSERT_EQ(a[q].size(), b[q].size());
    for (size_t j = 0; j < a[q].size(); ++j) {
      EXPECT_EQ(a[q][j].image, b[q][j].image);
    }
  }
}

TEST(InvertedFileSearch, AutoSwitchesAtTheMeasuredCrossover) {
  EXPECT_EQ(ResolveRetrievalSearch(RetrievalSearch::kAuto,
                                   kInvertedFileFromImages - 1),
            RetrievalSearch::kExact);
  EXPECT_EQ(
      ResolveRetrievalSearch(RetrievalSearch::kAuto, kInvertedFileFromImages),
      RetrievalSearch::kInvertedFile);
  EXPECT_EQ(ResolveRetrievalSearch(RetrievalSearch::kExact, 1000000),
            RetrievalSearch::kExact);
}

}  // namespace
}  // namespace vantage
