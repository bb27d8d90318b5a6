#include "features/retrieval/image_retrieval.h"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "features/retrieval/approximate_retrieval.h"
#include "pipeline/base/parallel_for.h"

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

double NeighbourRecall(const std::vector<std::vector<RetrievedImage>>& exact,
                       const std::vector<std::vector<RetrievedImage>>& found) {
  size_t hits = 0, total = 0;
  for (size_t q = 0; q < exact.size() && q < found.size(); ++q) {
    std::set<int> got;
    for (const RetrievedImage& r : found[q]) got.insert(r.image);
    for (const RetrievedImage& r : exact[q]) hits += got.count(r.image);
    total += exact[q].size();
  }
  return total ? static_cast<double>(hits) / total : 0;
}

RetrievalSearch ResolveRetrievalSearch(RetrievalSearch search, int64_t n) {
  if (search != RetrievalSearch::kAuto) return search;
  return n >= kInvertedFileFromImages ? RetrievalSearch::kInvertedFile
                                      : RetrievalSearch::kExact;
}

std::vector<std::vector<RetrievedImage>> RetrieveNearestImages(
    const GlobalDescriptorMatrix& descriptors, int k, int num_threads,
    RetrievalSearch search) {
  if (k < 1) throw std::invalid_argument("retrieval: k must be >= 1");
  const Eigen::Index n = descriptors.rows();
  if (n >= 2 &&
      ResolveRetrievalSearch(search, n) == RetrievalSearch::kInvertedFile) {
    return internal::RetrieveByInvertedFile(descriptors, k, num_threads, {});
  }
  std::vector<std::vector<RetrievedImage>> result(n);
  const Eigen::Index num_blocks = (n + kBlockRows - 1) / kBlockRows;
  ParallelFor(num_blocks, num_threads, [&](Eigen::Index b) {
    const Eigen::Index begin = b * kBlockRows;
    const Eigen::Index rows = std::min(kBlockRows, n - begin);
    const GlobalDescriptorMatrix block =
        descriptors.middleRows(begin, rows) * descriptors.transpose();
    for (Eigen::Index r = 0; r < rows; ++r) {
      result[begin + r] = TopK(block.row(r).data(), n, begin + r, k);
    }
  });
  return result;
}

}  // namespace vantage
