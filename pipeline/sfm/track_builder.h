// Tracks from verified matches: the connected components of the graph whose
// nodes are (image, keypoint) and whose edges are inlier matches, found by
// union-find. A component holding two keypoints of one image mixes tracks
// (a wrong match joined them); it is split again from its own matches,
// best supported first (SplitComponent in the .cc says how), leaving out
// each match that would join two keypoints of one image. Keypoints of one
// image at the same location and scale (SIFT's orientation twins) are one
// node: the lowest-indexed of them stands for all.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "pipeline/model/mapper_input.h"

namespace vantage {

using TrackId = uint32_t;

struct TrackSet {
  std::vector<std::vector<TrackElement>> tracks;  // each sorted by image id
  // (image id, keypoint index) -> track, for every keypoint in a track.
  std::unordered_map<uint64_t, TrackId> track_of;
  size_t num_inconsistent_split = 0;  // components that held duplicates
  // Inlier matches left out by the splits: they would have joined two
  // keypoints of one image.
  size_t num_conflicting_matches = 0;

  static uint64_t Key(ImageId image, Point2DIdx idx) {
    return (static_cast<uint64_t>(image) << 32) | idx;
  }
  const TrackId* Find(ImageId image, Point2DIdx idx) const {
    auto it = track_of.find(Key(image, idx));
    return it == track_of.end() ? nullptr : &it->second;
  }
};

// Tracks of at least two elements; deterministic (sorted by first element).
TrackSet BuildTracks(const MapperInput& input);

}  // namespace vantage
