#include "pipeline/global/cycle_check.h"

#include <algorithm>
#include <map>
#include <unordered_map>
#include <utility>

namespace vantage {

namespace {

// 64-bit key of an unordered image pair.
uint64_t PairKey(ImageId a, ImageId b) {
  if (a > b) std::swap(a, b);
  return (static_cast<uint64_t>(a) << 32) | b;
}

}  // namespace

CycleCheckResult CheckTriangles(const std::vector<RelativeRotation>& edges,
                                const std::vector<double>& tolerance_deg) {
  CycleCheckResult result;
  result.consistent.assign(edges.size(), true);
  std::unordered_map<uint64_t, size_t> edge_of;
  std::map<ImageId, std::vector<ImageId>> neighbours;
  for (size_t e = 0; e < edges.size(); ++e) {
    const uint64_t key = PairKey(edges[e].image1, edges[e].image2);
    if (edges[e].image1 == edges[e].image2 || !edge_of.emplace(key, e).second) {
      continue;
    }
    neighbours[edges[e].image1].push_back(edges[e].image2);
    neighbours[edges[e].image2].push_back(edges[e].image1);
  }
  for (auto& [id, list] : neighbours) std::sort(list.begin(), list.end());
  // The rotation from image a's camera to image b's, from either edge
  // direction.
  auto relative = [&](ImageId a, ImageId b, size_t* e) {
    *e = edge_of.at(PairKey(a, b));
    const RelativeRotation& r = edges[*e];
    return r.image1 == a ? r.rotation : Eigen::Matrix3d(r.rotation.transpose());
  };
  std::vector<int> in_triangles(edges.size(), 0), closed(edges.size(), 0);
  for (const auto& [key, e] : edge_of) {
    const ImageId i = edges[e].image1, j = edges[e].image2;
    const std::vector<ImageId>& ni = neighbours[i];
    const std::vector<ImageId>& nj = neighbours[j];
    std::vector<ImageId> common;
    std::set_intersection(ni.begin(), ni.end(), nj.begin(), nj.end(),
                          std::back_inserter(common));
    for (ImageId k : common) {
      // Each triangle once: from its edge whose third image is the largest.
      if (k < std::max(i, j)) continue;
      size_t e_jk, e_ki, e_ij;
      const Eigen::Matrix3d loop =
          relative(k, i, &e_ki) * relative(j, k, &e_jk) * relative(i, j, &e_ij);
      const double error = RotationAngleDeg(loop);
      const double tolerance =
          (tolerance_deg[e_ij] + tolerance_deg[e_jk] + tolerance_deg[e_ki]) / 3;
      ++result.triangles;
      const bool ok = error <= tolerance;
      result.closed_triangles += ok;
      for (size_t t : {e_ij, e_jk, e_ki}) {
        ++in_triangles[t];
        closed[t] += ok;
      }
    }
  }
  for (size_t e = 0; e < edges.size(); ++e) {
    const bool duplicate =
        edges[e].image1 == edges[e].image2 ||
        edge_of.at(PairKey(edges[e].image1, edges[e].image2)) != e;
    if (duplicate || (in_triangles[e] > 0 && closed[e] == 0)) {
      result.consistent[e] = false;
      ++result.removed;
    }
  }
  return result;
}

}  // namespace vantage
