// Descriptor matching: nearest neighbour with Lowe's ratio test and a
// mutual-nearest check.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "pipeline/model/feature_types.h"

namespace vantage {

// How nearest neighbours are found. Both give L2 distances on the uint8
// descriptors; tests/features/matching/matching_benchmark_test.cc measures
// both.
enum class MatcherBackend {
  kBruteForce,  // exact: blocked float GEMM, |a-b|^2 = |a|^2 + |b|^2 - 2ab
  kFlann,       // approximate: OpenCV FLANN randomised kd-trees
};

struct MatchOptions {
  double ratio = 0.8;   // best / second-best distance must be below this
  bool mutual = true;   // keep a match only if it is best in both directions
  int num_threads = 1;  // threads inside one pair (the stage parallelises
                        // across pairs instead)
  // Brute force by default: on full-size fountain pairs FLANN is faster only
  // at settings that lose 2-5% of the correct matches.
  MatcherBackend backend = MatcherBackend::kBruteForce;  // at Prepare time
  int flann_trees = 4;     // kd-trees per FLANN index (at Prepare time)
  int flann_checks = 128;  // leaves a FLANN query visits at most
  std::string Check() const;
};

// Descriptors of one image prepared once for matching against many (e.g.
// converted to float, norms precomputed, or an index built).
class PreparedDescriptors {
 public:
  virtual ~PreparedDescriptors() = default;
  virtual size_t size() const = 0;
  virtual MatcherBackend backend() const = 0;  // which Prepare built it
};

// Prepares for the default backend (MatchOptions().backend).
std::unique_ptr<PreparedDescriptors> PrepareDescriptors(
    const Descriptors& descriptors);
// Prepares for options.backend (FLANN: builds the index, seeded, so the
// same descriptors give the same index in any thread).
std::unique_ptr<PreparedDescriptors> PrepareDescriptors(
    const Descriptors& descriptors, const MatchOptions& options);

// Deterministic: the same descriptors give the same matches, in order of
// idx1. The ratio test compares distances, not squared distances (d1 <
// ratio * d2, Lowe's formulation); a query with a single candidate has no
// second neighbour and passes it. `a` and `b` must come from the same
// backend. Throws InputError if options.Check() fails.
std::vector<FeatureMatch> MatchDescriptors(const PreparedDescriptors& a,
                                           const PreparedDescriptors& b,
                                           const MatchOptions& options);

}  // namespace vantage
