#include "features/retrieval/pair_selection.h"

#include <algorithm>
#include <stdexcept>

namespace vantage {

std::vector<std::pair<int, int>> ExhaustivePairs(int num_images) {
  if (num_images < 0) {
    throw std::invalid_argument("ExhaustivePairs: negative image count");
  }
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(static_cast<size_t>(num_images) * std::max(0, num_images - 1) /
                2);
  for (int i = 0; i < num_images; ++i) {
    for (int j = i + 1; j < num_images; ++j) pairs.emplace_back(i, j);
  }
  return pairs;
}

std::vector<std::pair<int, int>> SequentialPairs(int num_images, int overlap) {
  if (num_images < 0) {
    throw std::invalid_argument("SequentialPairs: negative image count");
  }
  if (overlap < 1) {
    throw std::invalid_argument("SequentialPairs: overlap must be >= 1");
  }
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < num_images; ++i) {
    // Compare in 64 bits: i + overlap may overflow int for huge overlaps.
    const int last = static_cast<int>(std::min<long long>(
        num_images - 1, static_cast<long long>(i) + overlap));
    for (int j = i + 1; j <= last; ++j) pairs.emplace_back(i, j);
  }
  return pairs;
}

}  // namespace vantage
