#include "pipeline/stages/track_closure_pairs.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>

#include "pipeline/base/union_find.h"

namespace vantage {
namespace {

// Every feature of every image as one index: the image's offset plus the
// keypoint index.
class FeatureIndex {
 public:
  explicit FeatureIndex(std::vector<std::pair<ImageId, int>> num_keypoints)
      : images_(std::move(num_keypoints)) {
    std::sort(images_.begin(), images_.end());
    offsets_.reserve(images_.size() + 1);
    int64_t total = 0;
    for (const auto& [id, count] : images_) {
      offsets_.push_back(total);
      total += count;
    }
    offsets_.push_back(total);
  }

  int64_t size() const { return offsets_.back(); }

  int64_t Of(ImageId image, uint32_t feature) const {
    const auto it = std::lower_bound(images_.begin(), images_.end(), image,
                                     [](const std::pair<ImageId, int>& e,
                                        ImageId id) { return e.first < id; });
    if (it == images_.end() || it->first != image) {
      throw std::invalid_argument("track closure: unknown image " +
                                  std::to_string(image));
    }
    if (feature >= static_cast<uint32_t>(it->second)) {
      throw std::invalid_argument("track closure: feature " +
                                  std::to_string(feature) + " beyond image " +
                                  std::to_string(image) + "'s keypoints");
    }
    return offsets_[it - images_.begin()] + feature;
  }

  // (image, feature) of an index.
  std::pair<ImageId, uint32_t> At(int64_t index) const {
    const size_t k = std::upper_bound(offsets_.begin(), offsets_.end(), index) -
                     offsets_.begin() - 1;
    return {images_[k].first, static_cast<uint32_t>(index - offsets_[k])};
  }

 private:
  std::vector<std::pair<ImageId, int>> images_;  // by id
  std::vector<int64_t> offsets_;                 // images_.size() + 1
};

// One track's features, one per image, where the image holds only one of
// the track's features; sorted by image id.
using TrackFeatures = std::vector<std::pair<ImageId, uint32_t>>;

std::vector<TrackFeatures> BuildTracks(
    const std::vector<VerifiedInlierMatches>& verified,
    const FeatureIndex& index) {
  UnionFind sets(static_cast<size_t>(index.size()));
  std::vector<int64_t> touched;
  for (const VerifiedInlierMatches& pair : verified) {
    const auto [a, b] = ImageIdsFromPairId(pair.pair_id);
    for (const FeatureMatch& m : pair.inliers) {
      const int64_t x = index.Of(a, m.idx1);
      const int64_t y = index.Of(b, m.idx2);
      touched.push_back(x);
      touched.push_back(y);
      sets.Union(x, y);
    }
  }
  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  std::vector<std::pair<int64_t, int64_t>> by_root;  // (root, feature)
  by_root.reserve(touched.size());
  for (int64_t x : touched) by_root.emplace_back(sets.Find(x), x);
  std::sort(by_root.begin(), by_root.end());

  std::vector<TrackFeatures> tracks;
  for (size_t begin = 0; begin < by_root.size();) {
    size_t end = begin;
    while (end < by_root.size() && by_root[end].first == by_root[begin].first) {
      ++end;
    }
    TrackFeatures all;
    for (size_t k = begin; k < end; ++k) {
      all.push_back(index.At(by_root[k].second));
    }
    std::sort(all.begin(), all.end());
    TrackFeatures unique;  // images with one feature of the track
    for (size_t k = 0; k < all.size(); ++k) {
      const bool same_as_previous = k > 0 && all[k - 1].first == all[k].first;
      const bool same_as_next =
          k + 1 < all.size() && all[k + 1].first == all[k].first;
      if (!same_as_previous && !same_as_next) unique.push_back(all[k]);
    }
    if (unique.size() >= 2) tracks.push_back(std::move(unique));
    begin = end;
  }
  return tracks;
}

// Calls f(pair_id, feature in the first image, feature in the second) for
// every pair of the track's images.
template <typename F>
void ForEachPair(const TrackFeatures& track, F&& f) {
  for (size_t i = 0; i < track.size(); ++i) {
    for (size_t j = i + 1; j < track.size(); ++j) {
      f(PairIdFromImageIds(track[i].first, track[j].first), track[i].second,
        track[j].second);
    }
  }
}

// The pairs of at least min_shared_tracks that either image ranks among
// its max_pairs_per_image strongest (most shared tracks, then pair id).
std::set<PairId> KeptPairs(const std::unordered_map<PairId, int>& shared,
                           const TrackClosureOptions& options) {
  std::unordered_map<ImageId, std::vector<std::pair<int, PairId>>> by_image;
  for (const auto& [id, count] : shared) {
    if (count < options.min_shared_tracks) continue;
    const auto [a, b] = ImageIdsFromPairId(id);
    by_image[a].emplace_back(-count, id);
    by_image[b].emplace_back(-count, id);
  }
  std::set<PairId> kept;
  for (auto& [image, partners] : by_image) {
    std::sort(partners.begin(), partners.end());
    const size_t keep =
        std::min<size_t>(partners.size(), options.max_pairs_per_image);
    for (size_t k = 0; k < keep; ++k) kept.insert(partners[k].second);
  }
  return kept;
}

}  // namespace

std::string TrackClosureOptions::Check() const {
  if (min_shared_tracks < 0) return "the closure's shared tracks must be >= 0";
  if (max_pairs_per_image < 1) {
    return "the closure's pairs per image must be >= 1";
  }
  return "";
}

std::vector<ClosurePair> TrackClosurePairs(
    const std::vector<VerifiedInlierMatches>& verified,
    const std::vector<std::pair<ImageId, int>>& num_keypoints,
    const std::set<PairId>& tried, const TrackClosureOptions& options) {
  if (options.min_shared_tracks == 0) return {};
  const FeatureIndex index(num_keypoints);
  const std::vector<TrackFeatures> tracks = BuildTracks(verified, index);

  // Tried pairs are ranked too, so that each image's partners are its
  // strongest whatever was tried before: a second run keeps the same
  // pairs, and finds none left to add.
  std::unordered_map<PairId, int> shared;
  for (const TrackFeatures& track : tracks) {
    ForEachPair(track, [&](PairId id, uint32_t, uint32_t) { ++shared[id]; });
  }
  std::set<PairId> kept = KeptPairs(shared, options);
  for (auto it = kept.begin(); it != kept.end();) {
    it = tried.count(*it) ? kept.erase(it) : std::next(it);
  }

  std::unordered_map<PairId, std::vector<FeatureMatch>> matches;
  for (const TrackFeatures& track : tracks) {
    ForEachPair(track, [&](PairId id, uint32_t f1, uint32_t f2) {
      if (kept.count(id)) matches[id].push_back({f1, f2});
    });
  }
  std::vector<ClosurePair> pairs;
  pairs.reserve(kept.size());
  for (PairId id : kept) {
    std::vector<FeatureMatch>& m = matches[id];
    std::sort(m.begin(), m.end(),
              [](const FeatureMatch& x, const FeatureMatch& y) {
                return x.idx1 < y.idx1;
              });
    pairs.push_back({id, std::move(m)});
  }
  return pairs;
}

}  // namespace vantage
