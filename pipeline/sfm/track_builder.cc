#include "pipeline/sfm/track_builder.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <tuple>

namespace vantage {

namespace {

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  size_t Find(size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void Union(size_t a, size_t b) {
    a = Find(a), b = Find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<size_t> parent_;
};

// canonical[k]: the lowest index of a keypoint at exactly keypoint k's
// location and scale. SIFT gives a location with two orientation peaks two
// keypoints; matched separately they would make two tracks, i.e. two 3D
// points on top of each other, so both stand for one node.
std::vector<Point2DIdx> CanonicalKeypoints(const std::vector<Keypoint>& kps) {
  std::vector<Point2DIdx> order(kps.size());
  std::iota(order.begin(), order.end(), 0);
  auto key = [&kps](Point2DIdx k) {
    return std::make_tuple(kps[k].x, kps[k].y, kps[k].scale, k);
  };
  std::sort(order.begin(), order.end(),
            [&key](Point2DIdx a, Point2DIdx b) { return key(a) < key(b); });
  std::vector<Point2DIdx> canonical(kps.size());
  for (size_t i = 0; i < order.size(); ++i) {
    const Keypoint& k = kps[order[i]];
    const bool twin = i > 0 && kps[order[i - 1]].x == k.x &&
                      kps[order[i - 1]].y == k.y &&
                      kps[order[i - 1]].scale == k.scale;
    canonical[order[i]] = twin ? canonical[order[i - 1]] : order[i];
  }
  return canonical;
}

}  // namespace

TrackSet BuildTracks(const MapperInput& input) {
  // Dense node numbering: offset of each image's keypoints.
  std::map<ImageId, size_t> offset;
  size_t num_nodes = 0;
  for (const MapperImage& image : input.images) {
    offset[image.image_id] = num_nodes;
    num_nodes += image.keypoints.size();
  }
  std::vector<std::pair<ImageId, Point2DIdx>> node_of(num_nodes);
  std::vector<size_t> canonical_node(num_nodes);
  for (const MapperImage& image : input.images) {
    const size_t first = offset[image.image_id];
    const std::vector<Point2DIdx> canonical =
        CanonicalKeypoints(image.keypoints);
    for (size_t k = 0; k < image.keypoints.size(); ++k) {
      node_of[first + k] = {image.image_id, static_cast<Point2DIdx>(k)};
      canonical_node[first + k] = first + canonical[k];
    }
  }
  UnionFind uf(num_nodes);
  std::vector<uint32_t> degree(num_nodes, 0);
  std::vector<std::pair<size_t, size_t>> edges;
  for (const MapperPair& pair : input.pairs) {
    auto o1 = offset.find(pair.image_id1), o2 = offset.find(pair.image_id2);
    if (o1 == offset.end() || o2 == offset.end()) continue;
    for (const FeatureMatch& m : pair.geometry.inlier_matches) {
      const size_t a = canonical_node[o1->second + m.idx1];
      const size_t b = canonical_node[o2->second + m.idx2];
      uf.Union(a, b);
      edges.emplace_back(a, b);
    }
  }
  for (const auto& [a, b] : edges) ++degree[a], ++degree[b];

  // Gather components in the order of their roots (each root is its
  // component's smallest node, and every node of a component has an edge,
  // so a component is first met at its root).
  std::vector<int64_t> component_of(num_nodes, -1);
  std::vector<std::vector<size_t>> components;
  for (size_t n = 0; n < num_nodes; ++n) {
    if (degree[n] == 0) continue;
    const size_t root = uf.Find(n);
    if (component_of[root] < 0) {
      component_of[root] = static_cast<int64_t>(components.size());
      components.emplace_back();
    }
    components[component_of[root]].push_back(n);
  }

  TrackSet out;
  size_t elements = 0;
  for (const auto& nodes : components) elements += nodes.size();
  out.track_of.reserve(elements);
  std::vector<std::pair<ImageId, size_t>> best;  // per image, its keypoint
  for (const auto& nodes : components) {
    // Per image keep the best-connected keypoint (the first on a tie).
    best.clear();
    bool inconsistent = false;
    for (size_t n : nodes) {
      const ImageId image = node_of[n].first;
      auto it = std::find_if(best.begin(), best.end(), [image](const auto& b) {
        return b.first == image;
      });
      if (it == best.end()) {
        best.emplace_back(image, n);
        continue;
      }
      inconsistent = true;
      ++out.num_dropped_elements;
      if (degree[n] > degree[it->second]) it->second = n;
    }
    if (inconsistent) ++out.num_inconsistent_split;
    if (best.size() < 2) continue;
    std::sort(best.begin(), best.end());  // by image id (one entry each)
    std::vector<TrackElement> track;
    track.reserve(best.size());
    for (const auto& [image, n] : best) {
      track.push_back({image, node_of[n].second});
    }
    const TrackId id = static_cast<TrackId>(out.tracks.size());
    for (const TrackElement& el : track) {
      out.track_of[TrackSet::Key(el.image_id, el.point2d_idx)] = id;
    }
    out.tracks.push_back(std::move(track));
  }
  return out;
}

}  // namespace vantage
