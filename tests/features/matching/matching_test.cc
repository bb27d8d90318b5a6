// Descriptor matching (both backends) and pair selection: synthetic
// descriptor sets with known answers, an exact reference for the brute
// force, determinism, and agreement of the backends on real fountain-P11.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <random>
#include <thread>

#include "features/matching/matcher.h"
#include "features/retrieval/pair_selection.h"
#include "pipeline/base/error.h"
#include "tests/support/strecha_data.h"

namespace vantage {
namespace {

const MatcherBackend kBackends[] = {MatcherBackend::kBruteForce,
                                    MatcherBackend::kFlann};

const char* Name(MatcherBackend backend) {
  return backend == MatcherBackend::kFlann ? "flann" : "brute-force";
}

Descriptors RandomDescriptors(int n, std::mt19937* rng) {
  std::uniform_int_distribution<int> value(0, 255);
  Descriptors d(n, 128);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < 128; ++c) d(r, c) = static_cast<uint8_t>(value(*rng));
  }
  return d;
}

// `row` plus uniform noise in [-amplitude, amplitude], clamped to 0..255.
void AddNoise(const Descriptors& from, int row, int amplitude,
              std::mt19937* rng, Descriptors* to, int to_row) {
  std::uniform_int_distribution<int> noise(-amplitude, amplitude);
  for (int c = 0; c < 128; ++c) {
    (*to)(to_row, c) =
        static_cast<uint8_t>(std::clamp(from(row, c) + noise(*rng), 0, 255));
  }
}

std::vector<FeatureMatch> Match(const Descriptors& a, const Descriptors& b,
                                MatchOptions options) {
  return MatchDescriptors(*PrepareDescriptors(a, options),
                          *PrepareDescriptors(b, options), options);
}

// Exact reference with integer distances: nearest and second nearest by
// brute force, ratio test on distances, mutual check, ties to the lower
// index.
std::vector<FeatureMatch> ReferenceMatch(const Descriptors& a,
                                         const Descriptors& b, double ratio,
                                         bool mutual) {
  const int na = static_cast<int>(a.rows()), nb = static_cast<int>(b.rows());
  std::vector<int64_t> dist2(static_cast<size_t>(na) * nb);
  for (int i = 0; i < na; ++i) {
    for (int j = 0; j < nb; ++j) {
      int64_t s = 0;
      for (int c = 0; c < 128; ++c) {
        const int d = int(a(i, c)) - int(b(j, c));
        s += d * d;
      }
      dist2[static_cast<size_t>(i) * nb + j] = s;
    }
  }
  auto d = [&](int i, int j) { return dist2[static_cast<size_t>(i) * nb + j]; };
  std::vector<int> reverse(nb, -1);
  for (int j = 0; j < nb; ++j) {
    for (int i = 0; i < na; ++i) {
      if (reverse[j] < 0 || d(i, j) < d(reverse[j], j)) reverse[j] = i;
    }
  }
  std::vector<FeatureMatch> out;
  for (int i = 0; i < na; ++i) {
    int best = -1;
    int64_t d1 = INT64_MAX, d2 = INT64_MAX;
    for (int j = 0; j < nb; ++j) {
      if (d(i, j) < d1) {
        d2 = d1;
        d1 = d(i, j);
        best = j;
      } else if (d(i, j) < d2) {
        d2 = d(i, j);
      }
    }
    const bool passes = d2 == INT64_MAX ||
                        std::sqrt(double(d1)) < ratio * std::sqrt(double(d2));
    if (best >= 0 && passes && (!mutual || reverse[best] == i)) {
      out.push_back({uint32_t(i), uint32_t(best)});
    }
  }
  return out;
}

TEST(MatchOptionsTest, DefaultsAreValidAndBadValuesAreNamed) {
  EXPECT_EQ(MatchOptions().Check(), "");
  MatchOptions options;
  options.ratio = 0;
  EXPECT_NE(options.Check().find("ratio"), std::string::npos);
  options = {};
  options.num_threads = 0;
  EXPECT_NE(options.Check().find("num_threads"), std::string::npos);
  options = {};
  options.flann_checks = 0;
  EXPECT_NE(options.Check().find("flann_checks"), std::string::npos);
  std::mt19937 rng(1);
  const Descriptors d = RandomDescriptors(4, &rng);
  EXPECT_THROW(Match(d, d, options), InputError);
}

TEST(MatcherTest, BackendsCannotBeMixed) {
  std::mt19937 rng(1);
  const Descriptors d = RandomDescriptors(4, &rng);
  MatchOptions flann;
  flann.backend = MatcherBackend::kFlann;
  EXPECT_THROW(MatchDescriptors(*PrepareDescriptors(d),
                                *PrepareDescriptors(d, flann), flann),
               std::invalid_argument);
}

TEST(MatcherTest, EmptyAndSingleCandidateSets) {
  std::mt19937 rng(2);
  const Descriptors none(0, 128);
  const Descriptors one = RandomDescriptors(1, &rng);
  const Descriptors some = RandomDescriptors(5, &rng);
  for (MatcherBackend backend : kBackends) {
    MatchOptions options;
    options.backend = backend;
    EXPECT_TRUE(Match(none, some, options).empty()) << Name(backend);
    EXPECT_TRUE(Match(some, none, options).empty()) << Name(backend);
    // One candidate: no second neighbour, the ratio test cannot reject.
    const auto matches = Match(one, one, options);
    ASSERT_EQ(matches.size(), 1u) << Name(backend);
    EXPECT_EQ(matches[0], (FeatureMatch{0, 0}));
  }
}

TEST(MatcherTest, RecoversThePermutationOfAShuffledNoisyCopy) {
  std::mt19937 rng(3);
  const int n = 2000;
  const Descriptors a = RandomDescriptors(n, &rng);
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  Descriptors b(n, 128);
  for (int i = 0; i < n; ++i) AddNoise(a, i, 10, &rng, &b, perm[i]);
  for (MatcherBackend backend : kBackends) {
    MatchOptions options;
    options.backend = backend;
    const auto matches = Match(a, b, options);
    ASSERT_EQ(matches.size(), static_cast<size_t>(n)) << Name(backend);
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(matches[i].idx1, static_cast<uint32_t>(i));
      EXPECT_EQ(matches[i].idx2, static_cast<uint32_t>(perm[i]));
    }
  }
}

TEST(MatcherTest, RatioTestRejectsAmbiguousDuplicates) {
  std::mt19937 rng(4);
  const Descriptors a = RandomDescriptors(50, &rng);
  Descriptors b(51, 128);
  for (int i = 0; i < 50; ++i) AddNoise(a, i, 5, &rng, &b, i);
  // Candidate 50 is a second near-copy of query 7: two equally good
  // answers, so query 7 must not be matched at all.
  AddNoise(a, 7, 5, &rng, &b, 50);
  for (MatcherBackend backend : kBackends) {
    MatchOptions options;
    options.backend = backend;
    const auto matches = Match(a, b, options);
    EXPECT_EQ(matches.size(), 49u) << Name(backend);
    for (const FeatureMatch& m : matches) {
      EXPECT_NE(m.idx1, 7u) << Name(backend);
      EXPECT_EQ(m.idx1, m.idx2);
    }
    // A ratio of 1 only rejects exact ties; the duplicate is no exact tie.
    options.ratio = 1.0;
    EXPECT_EQ(Match(a, b, options).size(), 50u) << Name(backend);
  }
  // An exact duplicate fails even a ratio of 1: d1 < d2 is strict.
  b.row(50) = b.row(7);
  MatchOptions options;
  options.ratio = 1.0;
  EXPECT_EQ(Match(a, b, options).size(), 49u);
}

TEST(MatcherTest, MutualCheckRemovesManyToOneMatches) {
  std::mt19937 rng(5);
  const Descriptors base = RandomDescriptors(2, &rng);
  // Queries 0..4 are noisy copies of candidate 0, with growing noise; the
  // other candidate is far from all of them.
  Descriptors a(5, 128);
  for (int i = 0; i < 5; ++i) AddNoise(base, 0, 2 + 4 * i, &rng, &a, i);
  for (MatcherBackend backend : kBackends) {
    MatchOptions options;
    options.backend = backend;
    options.mutual = false;
    const auto one_way = Match(a, base, options);
    EXPECT_EQ(one_way.size(), 5u) << Name(backend);
    for (const FeatureMatch& m : one_way) EXPECT_EQ(m.idx2, 0u);
    options.mutual = true;
    const auto mutual = Match(a, base, options);
    ASSERT_EQ(mutual.size(), 1u) << Name(backend);
    EXPECT_EQ(mutual[0], (FeatureMatch{0, 0}));  // the least noisy copy
  }
}

TEST(MatcherTest, BruteForceIsExactAndThreadCountDoesNotMatter) {
  std::mt19937 rng(6);
  // 2500 queries are three blocks of the product against 900 candidates,
  // so 2 and 3 threads really split the work. 450 candidates are noisy
  // copies of queries (some very noisy, so the ratio test and the mutual
  // check both have work), the rest random.
  const Descriptors a = RandomDescriptors(2500, &rng);
  Descriptors b = RandomDescriptors(900, &rng);
  for (int i = 0; i < 450; ++i) {
    AddNoise(a, 5 * i, 20 + (i % 10) * 25, &rng, &b, 2 * i);
  }
  for (bool mutual : {true, false}) {
    const auto expected = ReferenceMatch(a, b, 0.8, mutual);
    ASSERT_GT(expected.size(), 100u);
    for (int threads : {1, 2, 3}) {
      MatchOptions options;
      options.mutual = mutual;
      options.num_threads = threads;
      EXPECT_EQ(Match(a, b, options), expected)
          << threads << " threads, mutual " << mutual;
    }
  }
}

TEST(MatcherTest, FlannIsDeterministicAcrossPreparationsAndThreads) {
  std::mt19937 rng(7);
  const Descriptors a = RandomDescriptors(3000, &rng);
  Descriptors b = RandomDescriptors(3000, &rng);
  for (int i = 0; i < 3000; i += 2) AddNoise(a, i, 50, &rng, &b, i);
  MatchOptions options;
  options.backend = MatcherBackend::kFlann;
  options.flann_checks = 16;  // approximate enough for the trees to matter
  const auto expected = Match(a, b, options);
  ASSERT_GT(expected.size(), 500u);
  std::vector<FeatureMatch> from_thread;
  std::thread other([&] { from_thread = Match(a, b, options); });
  other.join();
  EXPECT_EQ(from_thread, expected);
  options.num_threads = 2;
  EXPECT_EQ(Match(a, b, options), expected);
}

TEST(PairSelectionTest, ExhaustiveAndSequentialPairs) {
  using Pairs = std::vector<std::pair<int, int>>;
  EXPECT_EQ(ExhaustivePairs(0), Pairs());
  EXPECT_EQ(ExhaustivePairs(1), Pairs());
  EXPECT_EQ(ExhaustivePairs(4),
            (Pairs{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}));
  EXPECT_EQ(ExhaustivePairs(11).size(), 55u);
  EXPECT_EQ(SequentialPairs(5, 2),
            (Pairs{{0, 1}, {0, 2}, {1, 2}, {1, 3}, {2, 3}, {2, 4}, {3, 4}}));
  EXPECT_EQ(SequentialPairs(3, 1), (Pairs{{0, 1}, {1, 2}}));
  // An overlap beyond the image count is every pair, once.
  EXPECT_EQ(SequentialPairs(4, 100), ExhaustivePairs(4));
  EXPECT_THROW(SequentialPairs(4, 0), std::invalid_argument);
  EXPECT_THROW(ExhaustivePairs(-1), std::invalid_argument);
}

// ---- real data ----------------------------------------------------------

TEST(FountainMatchingTest, BackendsAgreeAndThreadsDoNotChangeMatches) {
  if (!testing_data::HaveStrecha("fountain-P11")) {
    GTEST_SKIP() << "fountain-P11 not found under " VANTAGE_SHARED_DATASETS;
  }
  const auto features = testing_data::StrechaFeatures(
      "fountain-P11", {0, 1}, testing_data::kTestImageSize,
      testing_data::kTestMaxFeatures);
  const Descriptors& a = features[0]->descriptors;
  const Descriptors& b = features[1]->descriptors;
  ASSERT_GT(a.rows(), 2000);
  ASSERT_GT(b.rows(), 2000);
  MatchOptions exact;
  const auto reference = Match(a, b, exact);
  exact.num_threads = 2;
  EXPECT_EQ(Match(a, b, exact), reference);
  MatchOptions flann;
  flann.backend = MatcherBackend::kFlann;
  const auto approximate = Match(a, b, flann);
  flann.num_threads = 2;
  EXPECT_EQ(Match(a, b, flann), approximate);
  // FLANN may miss a neighbour, so it finds a subset of the exact matches
  // plus a few that the true neighbour would have rejected.
  std::vector<FeatureMatch> common;
  auto less = [](const FeatureMatch& x, const FeatureMatch& y) {
    return std::make_pair(x.idx1, x.idx2) < std::make_pair(y.idx1, y.idx2);
  };
  std::set_intersection(reference.begin(), reference.end(), approximate.begin(),
                        approximate.end(), std::back_inserter(common), less);
  std::printf(
      "fountain 0-1 (%ld x %ld features): brute force %zu "
      "matches, FLANN %zu, common %zu\n",
      static_cast<long>(a.rows()), static_cast<long>(b.rows()),
      reference.size(), approximate.size(), common.size());
  EXPECT_GT(reference.size(), 1000u);
  EXPECT_GT(common.size(), 0.95 * reference.size());
  EXPECT_GT(common.size(), 0.97 * approximate.size());
}

}  // namespace
}  // namespace vantage
