// Shared between the matcher backends (not part of the public API): the
// per-query neighbour record each backend fills and the ratio / mutual
// selection they share, so both backends decide matches identically.
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "features/matching/matcher.h"

namespace vantage {
namespace matcher_internal {

constexpr float kNoDistance = std::numeric_limits<float>::infinity();

// The two nearest neighbours of one query, by squared L2 distance.
struct NearestTwo {
  int best = -1;
  float best_sq = kNoDistance;
  float second_sq = kNoDistance;
};

// Ratio test on distances and (if reverse_best is given) the mutual check;
// reverse_best[j] is the query nearest to candidate j, or -1 if unknown.
std::vector<FeatureMatch> SelectMatches(const std::vector<NearestTwo>& forward,
                                        const std::vector<int>* reverse_best,
                                        double ratio);

// Blocked GEMM brute force (gemm_matcher.cc).
std::unique_ptr<PreparedDescriptors> PrepareBruteForce(
    const Descriptors& descriptors);
void BruteForceNeighbors(const PreparedDescriptors& a,
                         const PreparedDescriptors& b, bool want_reverse,
                         int num_threads, std::vector<NearestTwo>* forward,
                         std::vector<int>* reverse_best);

// FLANN kd-trees (flann_matcher.cc).
std::unique_ptr<PreparedDescriptors> PrepareFlann(
    const Descriptors& descriptors, int num_trees);
void FlannNeighbors(const PreparedDescriptors& a, const PreparedDescriptors& b,
                    bool want_reverse, double ratio, int checks,
                    int num_threads, std::vector<NearestTwo>* forward,
                    std::vector<int>* reverse_best);

}  // namespace matcher_internal
}  // namespace vantage
