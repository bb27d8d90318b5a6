#include "pipeline/sfm/track_builder.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <tuple>

#include "pipeline/base/union_find.h"

namespace vantage {

namespace {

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

// A match between two nodes, with the inlier count of its pair.
struct Edge {
  size_t a, b;
  uint32_t pair_inliers;
};

// Splits one inconsistent component (`nodes` sorted, `edges` its matches
// in input order) into tracks with at most one keypoint per image, each
// a list of nodes in increasing order; adds the matches left out to
// *left_out.
//
// The matches are joined best supported first, and a match that would
// join two keypoints of one image is left out. A match's support is the
// number of nodes matched to both its ends: inside a true track of n
// views every match closes n - 2 such triangles, while a wrong match
// between two tracks closes none, so the true tracks are assembled before
// any wrong match is considered and it then finds them in conflict. Ties
// go to the pair with more inliers (more evidence), then to input order.
std::vector<std::vector<size_t>> SplitComponent(
    const std::vector<size_t>& nodes, const std::vector<Edge>& edges,
    const std::vector<uint32_t>& image_of, size_t* left_out) {
  const size_t m = nodes.size();
  auto local = [&nodes](size_t n) {
    return static_cast<size_t>(std::lower_bound(nodes.begin(), nodes.end(), n) -
                               nodes.begin());
  };
  // Neighbour lists (local indices, sorted, without repeats).
  std::vector<std::vector<size_t>> neighbours(m);
  std::vector<std::pair<size_t, size_t>> ends(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    ends[e] = {local(edges[e].a), local(edges[e].b)};
    neighbours[ends[e].first].push_back(ends[e].second);
    neighbours[ends[e].second].push_back(ends[e].first);
  }
  for (auto& list : neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  std::vector<uint32_t> support(edges.size(), 0);
  for (size_t e = 0; e < edges.size(); ++e) {
    const auto& x = neighbours[ends[e].first];
    const auto& y = neighbours[ends[e].second];
    size_t i = 0, j = 0;
    while (i < x.size() && j < y.size()) {
      if (x[i] < y[j]) {
        ++i;
      } else if (y[j] < x[i]) {
        ++j;
      } else {
        ++support[e], ++i, ++j;
      }
    }
  }
  std::vector<size_t> order(edges.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t p, size_t q) {
    if (support[p] != support[q]) return support[p] > support[q];
    return edges[p].pair_inliers > edges[q].pair_inliers;
  });

  // Union-find over the local nodes; each root keeps its images sorted.
  std::vector<size_t> parent(m);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&parent](size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<std::vector<uint32_t>> images(m);
  for (size_t i = 0; i < m; ++i) images[i] = {image_of[nodes[i]]};
  std::vector<uint32_t> merged;
  for (size_t e : order) {
    size_t a = find(ends[e].first), b = find(ends[e].second);
    if (a == b) continue;
    merged.clear();
    std::set_union(images[a].begin(), images[a].end(), images[b].begin(),
                   images[b].end(), std::back_inserter(merged));
    if (merged.size() != images[a].size() + images[b].size()) {
      ++*left_out;  // an image on both sides
      continue;
    }
    if (a > b) std::swap(a, b);
    parent[b] = a;
    images[a].swap(merged);
    std::vector<uint32_t>().swap(images[b]);
  }
  std::vector<std::vector<size_t>> tracks;
  std::vector<int64_t> track_of_root(m, -1);
  for (size_t i = 0; i < m; ++i) {
    const size_t root = find(i);
    if (images[root].size() < 2) continue;
    if (track_of_root[root] < 0) {
      track_of_root[root] = static_cast<int64_t>(tracks.size());
      tracks.emplace_back();
    }
    tracks[track_of_root[root]].push_back(nodes[i]);
  }
  return tracks;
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
  std::vector<uint32_t> image_of(num_nodes);  // dense image index
  for (size_t i = 0; i < input.images.size(); ++i) {
    const MapperImage& image = input.images[i];
    const size_t first = offset[image.image_id];
    const std::vector<Point2DIdx> canonical =
        CanonicalKeypoints(image.keypoints);
    for (size_t k = 0; k < image.keypoints.size(); ++k) {
      node_of[first + k] = {image.image_id, static_cast<Point2DIdx>(k)};
      canonical_node[first + k] = first + canonical[k];
      image_of[first + k] = static_cast<uint32_t>(i);
    }
  }
  UnionFind uf(num_nodes);
  std::vector<uint8_t> matched(num_nodes, 0);
  // Calls visit(a, b, pair inliers) for every match between two nodes.
  auto for_each_match = [&](const auto& visit) {
    for (const MapperPair& pair : input.pairs) {
      // A chained pair's correspondences are the tracks' own (track
      // closure): they would join nothing, but would add support to the
      // matches that split a mixed component, and change the split.
      if (pair.geometry.risks & kRiskChained) continue;
      auto o1 = offset.find(pair.image_id1), o2 = offset.find(pair.image_id2);
      if (o1 == offset.end() || o2 == offset.end()) continue;
      const auto inliers =
          static_cast<uint32_t>(pair.geometry.inlier_matches.size());
      for (const FeatureMatch& m : pair.geometry.inlier_matches) {
        const size_t a = canonical_node[o1->second + m.idx1];
        const size_t b = canonical_node[o2->second + m.idx2];
        if (a != b) visit(a, b, inliers);
      }
    }
  };
  for_each_match([&](size_t a, size_t b, uint32_t) {
    uf.Union(a, b);
    matched[a] = matched[b] = 1;
  });

  // Gather components in the order of their roots (each root is its
  // component's smallest node, and every node of a component has an edge,
  // so a component is first met at its root).
  std::vector<int64_t> component_of(num_nodes, -1);
  std::vector<std::vector<size_t>> components;
  for (size_t n = 0; n < num_nodes; ++n) {
    if (!matched[n]) continue;
    const size_t root = uf.Find(n);
    if (component_of[root] < 0) {
      component_of[root] = static_cast<int64_t>(components.size());
      components.emplace_back();
    }
    components[component_of[root]].push_back(n);
  }
  // A component with two keypoints of one image mixes tracks (a wrong
  // match joined them): only those are split, from their own matches. A
  // component's nodes are in increasing order, and nodes are numbered
  // image by image, so two keypoints of one image are neighbours in it.
  std::vector<uint8_t> inconsistent(components.size(), 0);
  for (size_t c = 0; c < components.size(); ++c) {
    const std::vector<size_t>& nodes = components[c];
    inconsistent[c] =
        std::adjacent_find(nodes.begin(), nodes.end(), [&](size_t x, size_t y) {
          return image_of[x] == image_of[y];
        }) != nodes.end();
  }
  // The matches of those components only, read again from the pairs:
  // most components are consistent, and holding every match of a large
  // folder would cost 24 bytes each.
  std::vector<std::vector<Edge>> edges_of(components.size());
  for_each_match([&](size_t a, size_t b, uint32_t inliers) {
    const int64_t c = component_of[uf.Find(a)];
    if (inconsistent[c]) edges_of[c].push_back({a, b, inliers});
  });

  TrackSet out;
  auto add_track = [&out, &node_of](const std::vector<size_t>& nodes) {
    std::vector<TrackElement> track;
    track.reserve(nodes.size());
    for (size_t n : nodes)
      track.push_back({node_of[n].first, node_of[n].second});
    std::sort(track.begin(), track.end(), [](const auto& x, const auto& y) {
      return x.image_id < y.image_id;  // one element per image
    });
    const TrackId id = static_cast<TrackId>(out.tracks.size());
    for (const TrackElement& el : track) {
      out.track_of[TrackSet::Key(el.image_id, el.point2d_idx)] = id;
    }
    out.tracks.push_back(std::move(track));
  };
  for (size_t c = 0; c < components.size(); ++c) {
    if (!inconsistent[c]) {
      add_track(components[c]);
      continue;
    }
    ++out.num_inconsistent_split;
    for (const std::vector<size_t>& track :
         SplitComponent(components[c], edges_of[c], image_of,
                        &out.num_conflicting_matches)) {
      add_track(track);
    }
  }
  return out;
}

}  // namespace vantage
