#include "features/retrieval/approximate_retrieval.h"

#include <faiss/Clustering.h>
#include <faiss/IndexFlat.h>
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "pipeline/base/parallel_for.h"

namespace vantage::internal {
namespace {

bool MoreSimilar(const RetrievedImage& a, const RetrievedImage& b) {
  return a.similarity != b.similarity ? a.similarity > b.similarity
                                      : a.image < b.image;
}

// Query rows per product: 256 x (list size) similarities at a time.
constexpr int kQueryBlock = 256;

// faiss runs on OpenMP's pool: the caller's thread count while in scope.
class OmpThreads {
 public:
  explicit OmpThreads(int threads) : previous_(omp_get_max_threads()) {
    omp_set_num_threads(std::max(1, threads));
  }
  ~OmpThreads() { omp_set_num_threads(previous_); }

 private:
  int previous_;
};

}  // namespace

std::vector<std::vector<RetrievedImage>> RetrieveByInvertedFile(
    const GlobalDescriptorMatrix& descriptors, int k, int num_threads,
    const InvertedFileOptions& options) {
  const Eigen::Index n = descriptors.rows();
  const int dims = static_cast<int>(descriptors.cols());
  const int lists = std::max(
      1, static_cast<int>(std::lround(std::sqrt(static_cast<double>(n)))));
  const int probes = std::min(options.probes, lists);

  // The lists' centres and each image's `probes` nearest centres.
  faiss::IndexFlatIP centres(dims);
  std::vector<float> centre_similarity(static_cast<size_t>(n) * probes);
  std::vector<faiss::Index::idx_t> probed(static_cast<size_t>(n) * probes);
  {
    const OmpThreads threads(num_threads);
    faiss::ClusteringParameters cp;
    cp.niter = options.training_iterations;
    cp.spherical = true;  // unit rows: centres on the sphere too
    cp.seed = static_cast<int>(options.seed);
    cp.max_points_per_centroid = options.training_rows_per_list;
    cp.min_points_per_centroid = 1;  // small folders: no warning
    cp.verbose = false;
    faiss::Clustering clustering(dims, lists, cp);
    clustering.train(n, descriptors.data(), centres);
    centres.search(n, descriptors.data(), probes, centre_similarity.data(),
                   probed.data());
  }

  // Each image belongs to the list of its nearest centre; it is compared
  // with the members of every list it probes.
  std::vector<std::vector<int>> members(lists), queries(lists);
  std::vector<std::vector<int>> slot(lists);  // which of the query's probes
  for (Eigen::Index q = 0; q < n; ++q) {
    for (int p = 0; p < probes; ++p) {
      const faiss::Index::idx_t list = probed[q * probes + p];
      if (list < 0) continue;
      if (p == 0) members[list].push_back(static_cast<int>(q));
      queries[list].push_back(static_cast<int>(q));
      slot[list].push_back(p);
    }
  }

  // Per image and probe, the k best of that list: each (image, probe)
  // slot is written by one list only, so the lists run in parallel.
  std::vector<std::vector<RetrievedImage>> best(static_cast<size_t>(n) *
                                                probes);
  ParallelFor(lists, num_threads, [&](Eigen::Index list) {
    const std::vector<int>& rows = members[list];
    if (rows.empty()) return;
    GlobalDescriptorMatrix list_rows(rows.size(), dims);
    for (size_t i = 0; i < rows.size(); ++i) {
      list_rows.row(i) = descriptors.row(rows[i]);
    }
    const std::vector<int>& asking = queries[list];
    for (size_t begin = 0; begin < asking.size(); begin += kQueryBlock) {
      const size_t count = std::min<size_t>(kQueryBlock, asking.size() - begin);
      GlobalDescriptorMatrix block(count, dims);
      for (size_t i = 0; i < count; ++i) {
        block.row(i) = descriptors.row(asking[begin + i]);
      }
      const GlobalDescriptorMatrix similarity = block * list_rows.transpose();
      for (size_t i = 0; i < count; ++i) {
        const int q = asking[begin + i];
        std::vector<RetrievedImage> found;
        found.reserve(rows.size());
        for (size_t j = 0; j < rows.size(); ++j) {
          if (rows[j] != q) found.push_back({rows[j], similarity(i, j)});
        }
        const size_t keep = std::min<size_t>(k, found.size());
        std::partial_sort(found.begin(), found.begin() + keep, found.end(),
                          MoreSimilar);
        found.resize(keep);
        best[static_cast<size_t>(q) * probes + slot[list][begin + i]] =
            std::move(found);
      }
    }
  });

  // Each image's k best over its probes, in the exact search's order: most
  // similar first, ties to the lower index (no image is in two lists).
  std::vector<std::vector<RetrievedImage>> result(n);
  for (Eigen::Index q = 0; q < n; ++q) {
    std::vector<RetrievedImage>& list = result[q];
    for (int p = 0; p < probes; ++p) {
      const auto& part = best[static_cast<size_t>(q) * probes + p];
      list.insert(list.end(), part.begin(), part.end());
    }
    const size_t keep = std::min<size_t>(k, list.size());
    std::partial_sort(list.begin(), list.begin() + keep, list.end(),
                      MoreSimilar);
    list.resize(keep);
  }
  return result;
}

}  // namespace vantage::internal
