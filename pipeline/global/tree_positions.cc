#include "pipeline/global/tree_positions.h"

#include <algorithm>
#include <deque>
#include <numeric>

namespace vantage {

std::map<ImageId, Eigen::Vector3d> SpanningTreeCenters(
    const std::vector<RelativeRotation>& pairs,
    const std::map<ImageId, Eigen::Matrix3d>& rotations) {
  std::vector<size_t> order;
  for (size_t e = 0; e < pairs.size(); ++e) {
    const RelativeRotation& p = pairs[e];
    if (p.translation.squaredNorm() > 0.5 && rotations.count(p.image1) &&
        rotations.count(p.image2)) {
      order.push_back(e);
    }
  }
  // Kruskal, heaviest first (ties: the lower image ids), deterministic.
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const RelativeRotation &pa = pairs[a], &pb = pairs[b];
    if (pa.weight != pb.weight) return pa.weight > pb.weight;
    return std::make_pair(pa.image1, pa.image2) <
           std::make_pair(pb.image1, pb.image2);
  });
  std::map<ImageId, ImageId> parent;
  for (const auto& [id, r] : rotations) parent[id] = id;
  auto find = [&](ImageId x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::map<ImageId, std::vector<size_t>> tree;
  for (size_t e : order) {
    const ImageId a = find(pairs[e].image1), b = find(pairs[e].image2);
    if (a == b) continue;
    parent[std::max(a, b)] = std::min(a, b);
    tree[pairs[e].image1].push_back(e);
    tree[pairs[e].image2].push_back(e);
  }
  // From the image with the most tree pairs (ties: the lower id), outwards:
  // x2 = R x1 + t means c1 - c2 = R2^T t (world frame, unit length).
  std::map<ImageId, Eigen::Vector3d> centers;
  if (tree.empty()) return centers;
  ImageId root = tree.begin()->first;
  for (const auto& [id, list] : tree) {
    if (list.size() > tree[root].size()) root = id;
  }
  centers[root] = Eigen::Vector3d::Zero();
  std::deque<ImageId> queue = {root};
  while (!queue.empty()) {
    const ImageId at = queue.front();
    queue.pop_front();
    for (size_t e : tree[at]) {
      const RelativeRotation& p = pairs[e];
      const Eigen::Vector3d c1_minus_c2 =
          rotations.at(p.image2).transpose() * p.translation.normalized();
      const ImageId next = p.image1 == at ? p.image2 : p.image1;
      if (centers.count(next)) continue;
      centers[next] = p.image1 == at
                          ? Eigen::Vector3d(centers[at] - c1_minus_c2)
                          : Eigen::Vector3d(centers[at] + c1_minus_c2);
      queue.push_back(next);
    }
  }
  return centers;
}

}  // namespace vantage
