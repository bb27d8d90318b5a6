// Track closure: the pairs that matching never compared but whose
// features the verified pairs already chain into common tracks. One place
// photographed hundreds of times overlaps far more images than retrieval's
// k nearest (on the first 100 of bonsai's walk 3,724 of the 4,950 pairs
// verify with 50 or more inliers; the 10 nearest find 16% of them), and
// matching each of those pairs whole costs the product of their features.
// But the k nearest chain most of them: two images 30 frames apart share
// tracks through the frames between them. Those shared tracks are
// correspondences already, so such a pair needs only its geometric
// verification, not descriptor matching (COLMAP's transitive matcher
// proposes the same pairs and then matches them whole).
//
// A closure pair adds no correspondence the tracks do not hold: its gain
// is the view graph's (relative poses between far-apart images, loop
// edges for rotation averaging and for the diagnosis), and it cannot join
// tracks by a wrong match the way wide matching can.
#pragma once

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "io/workspace/workspace_database.h"
#include "pipeline/model/feature_types.h"
#include "pipeline/model/types.h"

namespace vantage {

struct TrackClosureOptions {
  // A pair is proposed when the verified pairs chain at least this many
  // of its features into common tracks (0: off). A count of
  // correspondences, so resolution-free: the verification's own minimum
  // (VerificationOptions::min_inliers, 15), below which no model could be
  // accepted anyway.
  int min_shared_tracks = 15;
  // Each image keeps its partners with the most shared tracks, at most
  // this many, counting the pairs already tried (a pair stays if either
  // image keeps it), so that the pairs per image, and the cost per image,
  // stay bounded however many images see one place. 100 is more partners than
  // one image has among the first 100 of bonsai's walk (at most 99), and ten
  // times retrieval's k.
  int max_pairs_per_image = 100;

  std::string Check() const;  // empty if valid
};

struct VerifiedInlierMatches {
  PairId pair_id = 0;
  std::vector<FeatureMatch> inliers;  // idx1 in the pair's smaller image id
};

struct ClosurePair {
  PairId pair_id = 0;
  std::vector<FeatureMatch> matches;  // sorted by idx1
};

// The closure pairs not in `tried`, sorted by pair id. `num_keypoints`
// gives each image's keypoint count (image id -> count); a track counts
// for a pair only where each of the two images holds one feature of it (a
// track that reaches two features of one image is ambiguous there). Work
// is the sum over tracks of the square of their length. Throws
// std::invalid_argument for a match index beyond an image's keypoints or
// an unknown image (caller bugs). Deterministic.
std::vector<ClosurePair> TrackClosurePairs(
    const std::vector<VerifiedInlierMatches>& verified,
    const std::vector<std::pair<ImageId, int>>& num_keypoints,
    const std::set<PairId>& tried, const TrackClosureOptions& options);

}  // namespace vantage
