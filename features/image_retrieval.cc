#include "features/image_retrieval.h"

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <thread>

namespace vantage {
namespace {

// Query rows per block: 256 x n similarities (1 MB per 1,000 images).
constexpr Eigen::Index kBlockRows = 256;

std::vector<RetrievedImage> TopK(const float* similarities, Eigen::Index n,
                                 Eigen::Index self, int k) {
  std::vector<RetrievedImage> all;
  all.reserve(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (j != self) all.push_back({static_cast<int>(j), similarities[j]});
  }
  const size_t keep = std::min<size_t>(k, all.size());
  std::partial_sort(all.begin(), all.begin() + keep, all.end(),
                    [](const RetrievedImage& a, const RetrievedImage& b) {
                      return a.similarity != b.similarity
                                 ? a.similarity > b.similarity
                                 : a.image < b.image;
                    });
  all.resize(keep);
  return all;
}

}  // namespace

std::vector<std::vector<RetrievedImage>> RetrieveNearestImages(
    const GlobalDescriptorMatrix& descriptors, int k, int num_threads) {
  if (k < 1) throw std::invalid_argument("retrieval: k must be >= 1");
  const Eigen::Index n = descriptors.rows();
  std::vector<std::vector<RetrievedImage>> result(n);
  const Eigen::Index num_blocks = (n + kBlockRows - 1) / kBlockRows;
  std::atomic<Eigen::Index> next{0};
  auto work = [&] {
    GlobalDescriptorMatrix block;
    for (Eigen::Index b = next++; b < num_blocks; b = next++) {
      const Eigen::Index begin = b * kBlockRows;
      const Eigen::Index rows = std::min(kBlockRows, n - begin);
      block.noalias() =
          descriptors.middleRows(begin, rows) * descriptors.transpose();
      for (Eigen::Index r = 0; r < rows; ++r) {
        result[begin + r] = TopK(block.row(r).data(), n, begin + r, k);
      }
    }
  };
  std::vector<std::thread> threads;
  const int extra = static_cast<int>(std::min<Eigen::Index>(
                        std::max(1, num_threads), num_blocks)) -
                    1;
  for (int t = 0; t < extra; ++t) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  return result;
}

}  // namespace vantage
