// Nearest-neighbour queries over a point cloud through a nanoflann k-d tree.
// Queries run on several threads, each on its own contiguous slice of the
// query points and writing only its slice, so results are the same for any
// thread count.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

namespace vantage {

class NeighbourIndex {
 public:
  // `points` must outlive the index (the tree refers to it, no copy).
  explicit NeighbourIndex(const std::vector<Eigen::Vector3f>& points);
  ~NeighbourIndex();
  NeighbourIndex(const NeighbourIndex&) = delete;
  NeighbourIndex& operator=(const NeighbourIndex&) = delete;

  size_t size() const;

  // For every indexed point i, the distances to its k nearest other indexed
  // points, ascending, in out[i * k, i * k + k). k must be below size().
  std::vector<float> NeighbourDistances(int k, int threads) const;

  // For every query point, the distance to the nearest indexed point.
  std::vector<float> NearestDistances(
      const std::vector<Eigen::Vector3f>& queries, int threads) const;

  // For every indexed point, how many other indexed points lie within
  // `radius` of it.
  std::vector<uint32_t> CountWithinRadius(float radius, int threads) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace vantage
