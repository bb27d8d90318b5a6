// Track closure on hand-made verified pairs: which pairs it proposes, with
// which correspondences, and what it refuses.
#include "pipeline/stages/track_closure_pairs.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace vantage::testing {
namespace {

// `count` matches between images a < b: feature first + k of a with
// feature first + k of b.
VerifiedInlierMatches Chain(ImageId a, ImageId b, int count,
                            uint32_t first = 0) {
  VerifiedInlierMatches pair;
  pair.pair_id = PairIdFromImageIds(a, b);
  for (int k = 0; k < count; ++k) {
    pair.inliers.push_back({first + k, first + k});
  }
  return pair;
}

std::vector<std::pair<ImageId, int>> Images(int n, int keypoints = 100) {
  std::vector<std::pair<ImageId, int>> images;
  for (int i = 1; i <= n; ++i) images.emplace_back(i, keypoints);
  return images;
}

std::set<PairId> Tried(const std::vector<VerifiedInlierMatches>& pairs) {
  std::set<PairId> tried;
  for (const auto& p : pairs) tried.insert(p.pair_id);
  return tried;
}

// 1-2 and 2-3 share 20 features of image 2: 1-3 is proposed with exactly
// those 20 correspondences, mapped through image 2.
TEST(TrackClosure, ProposesThePairTwoVerifiedPairsChain) {
  std::vector<VerifiedInlierMatches> verified = {Chain(1, 2, 20)};
  VerifiedInlierMatches second;  // image 2's feature k with image 3's 50 + k
  second.pair_id = PairIdFromImageIds(2, 3);
  for (uint32_t k = 0; k < 20; ++k) second.inliers.push_back({k, 50 + k});
  verified.push_back(second);
  const std::vector<ClosurePair> pairs =
      TrackClosurePairs(verified, Images(3), Tried(verified), {});
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].pair_id, PairIdFromImageIds(1, 3));
  ASSERT_EQ(pairs[0].matches.size(), 20u);
  for (uint32_t k = 0; k < 20; ++k) {
    EXPECT_EQ(pairs[0].matches[k].idx1, k);
    EXPECT_EQ(pairs[0].matches[k].idx2, 50 + k);
  }
}

TEST(TrackClosure, NeedsTheMinimumOfSharedTracks) {
  const std::vector<VerifiedInlierMatches> verified = {Chain(1, 2, 14),
                                                       Chain(2, 3, 14)};
  TrackClosureOptions options;
  options.min_shared_tracks = 15;
  EXPECT_TRUE(
      TrackClosurePairs(verified, Images(3), Tried(verified), options).empty());
  options.min_shared_tracks = 14;
  EXPECT_EQ(
      TrackClosurePairs(verified, Images(3), Tried(verified), options).size(),
      1u);
  options.min_shared_tracks = 0;  // off
  EXPECT_TRUE(
      TrackClosurePairs(verified, Images(3), Tried(verified), options).empty());
}

// A pair already tried (whatever its result) is not proposed again.
TEST(TrackClosure, SkipsTriedPairs) {
  const std::vector<VerifiedInlierMatches> verified = {Chain(1, 2, 20),
                                                       Chain(2, 3, 20)};
  std::set<PairId> tried = Tried(verified);
  tried.insert(PairIdFromImageIds(1, 3));
  EXPECT_TRUE(TrackClosurePairs(verified, Images(3), tried, {}).empty());
}

// A track reaching two features of image 3 (feature k and 50 + k, through
// image 4) says nothing sure about which of them image 1 sees: it counts
// for no pair with image 3, but still for 1-4.
TEST(TrackClosure, AmbiguousTracksDoNotCountForTheImageTheyFork) {
  std::vector<VerifiedInlierMatches> verified = {Chain(1, 2, 20),
                                                 Chain(2, 3, 20)};
  VerifiedInlierMatches fork;  // image 3's 50 + k with image 4's k
  fork.pair_id = PairIdFromImageIds(3, 4);
  for (uint32_t k = 0; k < 20; ++k) fork.inliers.push_back({50 + k, k});
  verified.push_back(fork);
  verified.push_back(Chain(2, 4, 20));  // image 2's k with image 4's k
  const std::vector<ClosurePair> pairs =
      TrackClosurePairs(verified, Images(4), Tried(verified), {});
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].pair_id, PairIdFromImageIds(1, 4));
}

// A star: image 1 matched with 2 by 30 features, and 2 with j = 3..7 by
// 17 + j. So 1-j shares 17 + j tracks, and j-k (j < k) 17 + j. With one
// pair an image, each j keeps 1-j (its strongest with 2-j, which is
// tried; a tie goes to the smaller pair id), image 1 keeps 1-2 (tried):
// the pairs among 3..7 are dropped by both their images.
TEST(TrackClosure, KeepsEachImagesStrongestPartners) {
  std::vector<VerifiedInlierMatches> verified = {Chain(1, 2, 30)};
  for (int j = 3; j <= 7; ++j) verified.push_back(Chain(2, j, 17 + j));
  TrackClosureOptions options;
  options.max_pairs_per_image = 1;
  std::vector<ClosurePair> pairs =
      TrackClosurePairs(verified, Images(7), Tried(verified), options);
  std::set<PairId> ids;
  for (const ClosurePair& p : pairs) ids.insert(p.pair_id);
  for (int j = 3; j <= 7; ++j) {
    EXPECT_EQ(ids.count(PairIdFromImageIds(1, j)), 1u) << j;
  }
  EXPECT_EQ(ids.size(), 5u);
  options.max_pairs_per_image = 100;
  pairs = TrackClosurePairs(verified, Images(7), Tried(verified), options);
  EXPECT_EQ(pairs.size(), 5u + 10u);  // 1-j and every j-k of 3..7
}

// The cap counts the pairs tried before: a second run with the first's
// pairs tried adds nothing (otherwise each run would add the next ones).
TEST(TrackClosure, ASecondRunAddsNothing) {
  std::vector<VerifiedInlierMatches> verified = {Chain(1, 2, 30)};
  for (int j = 3; j <= 7; ++j) verified.push_back(Chain(2, j, 17 + j));
  TrackClosureOptions options;
  options.max_pairs_per_image = 3;
  std::set<PairId> tried = Tried(verified);
  const std::vector<ClosurePair> first =
      TrackClosurePairs(verified, Images(7), tried, options);
  ASSERT_FALSE(first.empty());
  for (const ClosurePair& p : first) tried.insert(p.pair_id);
  EXPECT_TRUE(TrackClosurePairs(verified, Images(7), tried, options).empty());
}

TEST(TrackClosure, RefusesAMatchBeyondTheKeypoints) {
  const std::vector<VerifiedInlierMatches> verified = {Chain(1, 2, 20, 90)};
  EXPECT_THROW(TrackClosurePairs(verified, Images(2), {}, {}),
               std::invalid_argument);
  EXPECT_THROW(TrackClosurePairs({Chain(1, 9, 2)}, Images(2), {}, {}),
               std::invalid_argument);
}

TEST(TrackClosure, ChecksItsOptions) {
  TrackClosureOptions options;
  EXPECT_EQ(options.Check(), "");
  options.max_pairs_per_image = 0;
  EXPECT_NE(options.Check(), "");
  options = {};
  options.min_shared_tracks = -1;
  EXPECT_NE(options.Check(), "");
}

}  // namespace
}  // namespace vantage::testing
