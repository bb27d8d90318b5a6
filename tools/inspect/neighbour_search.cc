#include "tools/inspect/neighbour_search.h"

#include <algorithm>
#include <cmath>
#include <nanoflann.hpp>

#include "pipeline/base/parallel_for.h"

namespace vantage {
namespace {

// nanoflann's dataset interface over the caller's points (no copy).
struct CloudAdaptor {
  const std::vector<Eigen::Vector3f>& points;

  size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(size_t i, size_t dim) const { return points[i][dim]; }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;  // let nanoflann compute it
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>, CloudAdaptor, 3,
    uint32_t>;

// Counts the points within a radius without storing them.
class CountingResultSet {
 public:
  explicit CountingResultSet(float radius_sq) : radius_sq_(radius_sq) {}
  void init() {}
  void clear() { count_ = 0; }
  size_t size() const { return count_; }
  bool full() const { return true; }
  bool addPoint(float distance_sq, uint32_t) {
    if (distance_sq < radius_sq_) ++count_;
    return true;
  }
  float worstDist() const { return radius_sq_; }
  size_t count() const { return count_; }

 private:
  float radius_sq_;
  size_t count_ = 0;
};

}  // namespace

struct NeighbourIndex::Tree {
  explicit Tree(const std::vector<Eigen::Vector3f>& points)
      : adaptor{points},
        index(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}
  CloudAdaptor adaptor;
  KdTree index;
};

NeighbourIndex::NeighbourIndex(const std::vector<Eigen::Vector3f>& points)
    : tree_(std::make_unique<Tree>(points)) {}

NeighbourIndex::~NeighbourIndex() = default;

size_t NeighbourIndex::size() const { return tree_->adaptor.points.size(); }

std::vector<float> NeighbourIndex::NeighbourDistances(int k,
                                                      int threads) const {
  const std::vector<Eigen::Vector3f>& points = tree_->adaptor.points;
  const size_t n = points.size();
  const size_t kk = static_cast<size_t>(std::max(0, k));
  std::vector<float> out(n * kk, 0.0f);
  if (kk == 0 || kk >= n) return out;  // the contract asks k < size()
  // Queries in the tree's own order: neighbouring queries visit the same
  // nodes, which keeps them in cache (about twice as fast as file order).
  const std::vector<uint32_t>& order = tree_->index.vAcc;
  ParallelForSlices(n, threads, [&](size_t begin, size_t end) {
    std::vector<uint32_t> indices(kk + 1);
    std::vector<float> dist_sq(kk + 1);
    for (size_t o = begin; o < end; ++o) {
      const size_t i = order[o];
      const size_t found = tree_->index.knnSearch(
          points[i].data(), kk + 1, indices.data(), dist_sq.data());
      // The point itself is among the results (first, unless duplicates
      // tie with it); drop it, or the farthest when ties pushed it out.
      size_t skip = found - 1;
      for (size_t j = 0; j < found; ++j) {
        if (indices[j] == i) {
          skip = j;
          break;
        }
      }
      float* row = out.data() + i * kk;
      for (size_t j = 0, w = 0; j < found && w < kk; ++j) {
        if (j != skip) row[w++] = std::sqrt(dist_sq[j]);
      }
    }
  });
  return out;
}

std::vector<float> NeighbourIndex::NearestDistances(
    const std::vector<Eigen::Vector3f>& queries, int threads) const {
  std::vector<float> out(queries.size(), 0.0f);
  if (size() == 0) return out;
  ParallelForSlices(queries.size(), threads, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      uint32_t index;
      float dist_sq;
      tree_->index.knnSearch(queries[i].data(), 1, &index, &dist_sq);
      out[i] = std::sqrt(dist_sq);
    }
  });
  return out;
}

std::vector<uint32_t> NeighbourIndex::CountWithinRadius(float radius,
                                                        int threads) const {
  const std::vector<Eigen::Vector3f>& points = tree_->adaptor.points;
  std::vector<uint32_t> out(points.size(), 0);
  const float radius_sq = radius * radius;
  const std::vector<uint32_t>& order = tree_->index.vAcc;  // as above
  ParallelForSlices(points.size(), threads, [&](size_t begin, size_t end) {
    for (size_t o = begin; o < end; ++o) {
      const size_t i = order[o];
      CountingResultSet counter(radius_sq);
      tree_->index.findNeighbors(counter, points[i].data(),
                                 nanoflann::SearchParams(32, 0, false));
      // The point itself is at distance 0 (< radius unless radius is 0).
      const size_t count = counter.count();
      out[i] =
          static_cast<uint32_t>(count > 0 && radius > 0 ? count - 1 : count);
    }
  });
  return out;
}

}  // namespace vantage
