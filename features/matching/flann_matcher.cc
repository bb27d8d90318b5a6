// Approximate nearest neighbours with OpenCV's FLANN randomised kd-trees
// (the index cv::FlannBasedMatcher builds), searched with cv::flann::Index
// directly so one prepared index serves concurrent queries.
//
// Determinism: building the trees draws from cv::theRNG(), which is
// thread-local; we seed it for the build and restore it afterwards, so the
// same descriptors give the same trees in any thread. Searches are
// read-only and visit leaves in a fixed best-bin-first order.
#include <opencv2/core.hpp>
#include <opencv2/flann.hpp>
#include <stdexcept>

#include "features/matching/matcher_internal.h"
#include "pipeline/base/parallel_for.h"

namespace vantage {
namespace matcher_internal {
namespace {

constexpr uint64_t kIndexSeed = 0x5eed;  // fixed: the trees are an
                                         // implementation detail

class FlannDescriptors : public PreparedDescriptors {
 public:
  FlannDescriptors(const Descriptors& descriptors, int num_trees) {
    cv::Mat bytes(static_cast<int>(descriptors.rows()), 128, CV_8U,
                  const_cast<uint8_t*>(descriptors.data()));
    bytes.convertTo(values_, CV_32F);
    if (values_.rows == 0) return;
    const cv::RNG saved = cv::theRNG();
    cv::theRNG() = cv::RNG(kIndexSeed);
    index_.build(values_, cv::flann::KDTreeIndexParams(num_trees),
                 cvflann::FLANN_DIST_L2);
    cv::theRNG() = saved;
  }
  size_t size() const override { return values_.rows; }
  MatcherBackend backend() const override { return MatcherBackend::kFlann; }
  const cv::Mat& values() const { return values_; }

  // k nearest neighbours of rows [begin, end) of `queries`; squared L2.
  void Search(const cv::Mat& queries, int k, int checks, cv::Mat* indices,
              cv::Mat* sq_dists) const {
    // knnSearch is not const in OpenCV's API but only reads the index.
    const_cast<cv::flann::Index&>(index_).knnSearch(
        queries, *indices, *sq_dists, k, cv::flann::SearchParams(checks));
  }

 private:
  cv::Mat values_;  // the index refers to these rows; keep them alive
  cv::flann::Index index_;
};

const FlannDescriptors& AsFlann(const PreparedDescriptors& d) {
  const auto* flann = dynamic_cast<const FlannDescriptors*>(&d);
  if (flann == nullptr) {
    throw std::invalid_argument("FlannNeighbors: wrong descriptor type");
  }
  return *flann;
}

// Nearest `k` of each query row, split into contiguous row ranges over
// threads; each row's result depends only on that row.
void ParallelSearch(const FlannDescriptors& index, const cv::Mat& queries,
                    int k, int checks, int num_threads, cv::Mat* indices,
                    cv::Mat* sq_dists) {
  const int n = queries.rows;
  *indices = cv::Mat(n, k, CV_32S);
  *sq_dists = cv::Mat(n, k, CV_32F);
  num_threads = std::max(1, std::min(num_threads, n / 64 + 1));
  ParallelForSlices(n, num_threads, [&](int begin, int end) {
    if (begin == end) return;
    cv::Mat part_indices, part_dists;
    index.Search(queries.rowRange(begin, end), k, checks, &part_indices,
                 &part_dists);
    part_indices.copyTo(indices->rowRange(begin, end));
    part_dists.copyTo(sq_dists->rowRange(begin, end));
  });
}

}  // namespace

std::unique_ptr<PreparedDescriptors> PrepareFlann(
    const Descriptors& descriptors, int num_trees) {
  return std::make_unique<FlannDescriptors>(descriptors, num_trees);
}

void FlannNeighbors(const PreparedDescriptors& a_base,
                    const PreparedDescriptors& b_base, bool want_reverse,
                    double ratio, int checks, int num_threads,
                    std::vector<NearestTwo>* forward,
                    std::vector<int>* reverse_best) {
  const FlannDescriptors& a = AsFlann(a_base);
  const FlannDescriptors& b = AsFlann(b_base);
  const int na = static_cast<int>(a.size());
  const int nb = static_cast<int>(b.size());
  const int k = nb >= 2 ? 2 : 1;
  cv::Mat indices, sq_dists;
  ParallelSearch(b, a.values(), k, checks, num_threads, &indices, &sq_dists);
  forward->assign(na, NearestTwo());
  for (int i = 0; i < na; ++i) {
    NearestTwo& n = (*forward)[i];
    n.best = indices.at<int>(i, 0);
    n.best_sq = sq_dists.at<float>(i, 0);
    if (k == 2 && indices.at<int>(i, 1) >= 0) {
      n.second_sq = sq_dists.at<float>(i, 1);
    }
  }
  if (!want_reverse) return;

  // The mutual check needs the nearest query only for candidates that
  // survive the ratio test: search a's index with just those rows of b.
  const double ratio_sq = ratio * ratio;
  std::vector<char> wanted(nb, 0);
  for (const NearestTwo& n : *forward) {
    if (n.best >= 0 && n.best_sq < ratio_sq * n.second_sq) wanted[n.best] = 1;
  }
  std::vector<int> candidates;
  for (int j = 0; j < nb; ++j) {
    if (wanted[j]) candidates.push_back(j);
  }
  reverse_best->assign(nb, -1);
  if (candidates.empty()) return;
  cv::Mat rows(static_cast<int>(candidates.size()), 128, CV_32F);
  for (size_t r = 0; r < candidates.size(); ++r) {
    b.values().row(candidates[r]).copyTo(rows.row(static_cast<int>(r)));
  }
  cv::Mat rev_indices, rev_dists;
  ParallelSearch(a, rows, 1, checks, num_threads, &rev_indices, &rev_dists);
  for (size_t r = 0; r < candidates.size(); ++r) {
    (*reverse_best)[candidates[r]] = rev_indices.at<int>(static_cast<int>(r));
  }
}

}  // namespace matcher_internal
}  // namespace vantage
