#include "features/matching/matcher.h"

#include <functional>
#include <stdexcept>

#include "features/matching/matcher_internal.h"
#include "pipeline/base/error.h"

namespace vantage {

std::string MatchOptions::Check() const {
  if (!(ratio > 0 && ratio <= 1)) return "ratio must be in (0, 1]";
  if (num_threads < 1) return "num_threads must be >= 1";
  if (flann_trees < 1) return "flann_trees must be >= 1";
  if (flann_checks < 1) return "flann_checks must be >= 1";
  return "";
}

namespace matcher_internal {

std::vector<FeatureMatch> SelectMatches(const std::vector<NearestTwo>& forward,
                                        const std::vector<int>* reverse_best,
                                        double ratio) {
  // d1 < ratio * d2 on distances is d1^2 < ratio^2 * d2^2 on the squared
  // distances the backends compute; an infinite d2 (no second candidate)
  // passes.
  const double ratio_sq = ratio * ratio;
  std::vector<FeatureMatch> matches;
  for (size_t i = 0; i < forward.size(); ++i) {
    const NearestTwo& n = forward[i];
    if (n.best < 0) continue;
    if (!(static_cast<double>(n.best_sq) <
          ratio_sq * static_cast<double>(n.second_sq))) {
      continue;
    }
    if (reverse_best != nullptr &&
        (*reverse_best)[n.best] != static_cast<int>(i)) {
      continue;
    }
    matches.push_back(
        {static_cast<uint32_t>(i), static_cast<uint32_t>(n.best)});
  }
  return matches;
}

}  // namespace matcher_internal

std::unique_ptr<PreparedDescriptors> PrepareDescriptors(
    const Descriptors& descriptors) {
  return PrepareDescriptors(descriptors, MatchOptions());
}

std::unique_ptr<PreparedDescriptors> PrepareDescriptors(
    const Descriptors& descriptors, const MatchOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("matching options: " + problem);
  switch (options.backend) {
    case MatcherBackend::kBruteForce:
      return matcher_internal::PrepareBruteForce(descriptors);
    case MatcherBackend::kFlann:
      return matcher_internal::PrepareFlann(descriptors, options.flann_trees);
  }
  throw std::invalid_argument("PrepareDescriptors: unknown backend");
}

std::vector<FeatureMatch> MatchDescriptors(const PreparedDescriptors& a,
                                           const PreparedDescriptors& b,
                                           const MatchOptions& options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("matching options: " + problem);
  if (a.backend() != b.backend()) {
    throw std::invalid_argument(
        "MatchDescriptors: descriptors prepared for different backends");
  }
  if (a.size() == 0 || b.size() == 0) return {};
  std::vector<matcher_internal::NearestTwo> forward;
  std::vector<int> reverse_best;
  if (a.backend() == MatcherBackend::kBruteForce) {
    matcher_internal::BruteForceNeighbors(
        a, b, options.mutual, options.num_threads, &forward, &reverse_best);
  } else {
    matcher_internal::FlannNeighbors(a, b, options.mutual, options.ratio,
                                     options.flann_checks, options.num_threads,
                                     &forward, &reverse_best);
  }
  return matcher_internal::SelectMatches(
      forward, options.mutual ? &reverse_best : nullptr, options.ratio);
}

}  // namespace vantage
