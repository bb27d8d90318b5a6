#include "pipeline/global/view_graph_partition.h"

#include <metis.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace vantage {

std::vector<std::vector<ImageId>> PartitionViewGraph(
    const MapperInput& input, const ViewGraphPartitionOptions& options) {
  // Vertices: the images in some pair, by id.
  std::map<ImageId, idx_t> vertex;
  std::vector<ImageId> image_of;
  for (const MapperPair& p : input.pairs) {
    for (ImageId id : {p.image_id1, p.image_id2}) {
      if (vertex.emplace(id, 0).second) image_of.push_back(id);
    }
  }
  std::sort(image_of.begin(), image_of.end());
  for (size_t v = 0; v < image_of.size(); ++v) {
    vertex[image_of[v]] = static_cast<idx_t>(v);
  }
  const idx_t n = static_cast<idx_t>(image_of.size());
  const int parts = static_cast<int>(
      std::ceil(static_cast<double>(n) / std::max(1, options.max_images)));
  if (parts <= 1) return {image_of};

  // Adjacency (CSR), weights the inlier counts.
  std::vector<std::map<idx_t, idx_t>> neighbours(n);
  for (const MapperPair& p : input.pairs) {
    const idx_t a = vertex.at(p.image_id1), b = vertex.at(p.image_id2);
    const idx_t w = std::max<idx_t>(
        1, static_cast<idx_t>(p.geometry.inlier_matches.size()));
    neighbours[a][b] += w;
    neighbours[b][a] += w;
  }
  std::vector<idx_t> xadj(n + 1, 0), adjncy, adjwgt;
  for (idx_t v = 0; v < n; ++v) {
    for (const auto& [u, w] : neighbours[v]) {
      adjncy.push_back(u);
      adjwgt.push_back(w);
    }
    xadj[v + 1] = static_cast<idx_t>(adjncy.size());
  }
  idx_t metis_options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(metis_options);
  metis_options[METIS_OPTION_SEED] = options.seed;
  metis_options[METIS_OPTION_CONTIG] = 1;  // each part one connected piece
  idx_t ncon = 1, nparts = parts, cut = 0;
  std::vector<idx_t> part(n, 0);
  idx_t nvtxs = n;
  int status =
      METIS_PartGraphKway(&nvtxs, &ncon, xadj.data(), adjncy.data(), nullptr,
                          nullptr, adjwgt.data(), &nparts, nullptr, nullptr,
                          metis_options, &cut, part.data());
  if (status != METIS_OK) {
    // Contiguous parts cannot be had on a disconnected graph: without.
    metis_options[METIS_OPTION_CONTIG] = 0;
    status =
        METIS_PartGraphKway(&nvtxs, &ncon, xadj.data(), adjncy.data(), nullptr,
                            nullptr, adjwgt.data(), &nparts, nullptr, nullptr,
                            metis_options, &cut, part.data());
  }
  if (status != METIS_OK) return {image_of};

  std::vector<std::set<idx_t>> members(parts);
  for (idx_t v = 0; v < n; ++v) members[part[v]].insert(v);
  std::vector<std::vector<ImageId>> clusters;
  for (const std::set<idx_t>& core : members) {
    if (core.empty()) continue;
    // Grown one image at a time by the outside image with the most inliers
    // into the cluster so far (ties: the lower id), so that the overlap
    // reaches past the images next to the cut.
    std::set<idx_t> cluster_set = core;
    std::map<idx_t, idx_t> tie;
    auto add_ties = [&](idx_t v) {
      for (const auto& [u, w] : neighbours[v]) {
        if (!cluster_set.count(u)) tie[u] += w;
      }
    };
    for (idx_t v : core) add_ties(v);
    const auto extra =
        static_cast<size_t>(std::ceil(options.overlap * core.size()));
    for (size_t added = 0; added < extra && !tie.empty(); ++added) {
      auto best = tie.begin();
      for (auto it = tie.begin(); it != tie.end(); ++it) {
        if (it->second > best->second) best = it;
      }
      const idx_t v = best->first;
      tie.erase(best);
      cluster_set.insert(v);
      add_ties(v);
      tie.erase(v);
    }
    std::vector<ImageId> cluster;
    for (idx_t v : cluster_set) cluster.push_back(image_of[v]);
    std::sort(cluster.begin(), cluster.end());
    clusters.push_back(std::move(cluster));
  }
  return clusters;
}

}  // namespace vantage
