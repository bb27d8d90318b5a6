#include "pipeline/stages/image_diagnosis.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

namespace vantage {
namespace {

// A match whose keypoints are this close in the two images did not move:
// SIFT localises a keypoint to a few tenths of a pixel, and any change of
// viewpoint, even a turn on a tripod, moves features by far more.
constexpr float kSamePixelPx = 1.0f;
// Two images are copies when at least this fraction of the smaller one's
// keypoints matched at the same pixel; photos of one scene from two places
// share a fraction of their features, never most of them unmoved.
constexpr double kCopyFraction = 0.5;

struct ImageRow {
  std::string name;
  int num_keypoints = 0;
};

// Union-find over image ids, for groups of copies.
class Groups {
 public:
  ImageId Root(ImageId id) {
    auto it = parent_.find(id);
    if (it == parent_.end() || it->second == id) return id;
    return it->second = Root(it->second);
  }
  void Join(ImageId a, ImageId b) {
    a = Root(a);
    b = Root(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
    parent_.emplace(a, a);
    parent_.emplace(b, b);
  }
  const std::map<ImageId, ImageId>& members() const { return parent_; }

 private:
  std::map<ImageId, ImageId> parent_;
};

// The fraction of the smaller image's keypoints that `matches` pairs with
// a keypoint at the same pixel of the other image.
double UnmovedFraction(const std::vector<Keypoint>& k1,
                       const std::vector<Keypoint>& k2,
                       const std::vector<FeatureMatch>& matches) {
  const size_t smaller = std::min(k1.size(), k2.size());
  if (smaller == 0) return 0;
  size_t unmoved = 0;
  for (const FeatureMatch& m : matches) {
    if (m.idx1 >= k1.size() || m.idx2 >= k2.size()) continue;
    const float dx = k1[m.idx1].x - k2[m.idx2].x;
    const float dy = k1[m.idx1].y - k2[m.idx2].y;
    if (std::hypot(dx, dy) < kSamePixelPx) ++unmoved;
  }
  return static_cast<double>(unmoved) / smaller;
}

std::string Percent(double fraction) {
  return std::to_string(static_cast<int>(std::floor(100 * fraction))) + "%";
}

}  // namespace

std::map<ImageId, std::string> DiagnoseDegenerateImages(
    WorkspaceDatabase& db, const std::vector<PairId>& selected) {
  std::map<ImageId, ImageRow> images;
  for (const WorkspaceImage& image : db.ReadImages()) {
    images[image.image_id] = {image.name, image.num_keypoints};
  }
  const std::set<PairId> selected_set(selected.begin(), selected.end());

  // Copies: only pairs that matched most of the smaller image's keypoints
  // can be copies, so only theirs are read.
  Groups copies;
  std::map<ImageId, double> unmoved_of;  // the best copy evidence per image
  std::map<ImageId, std::vector<Keypoint>> keypoints;
  auto keypoints_of = [&](ImageId id) -> const std::vector<Keypoint>& {
    auto it = keypoints.find(id);
    if (it == keypoints.end())
      it = keypoints.emplace(id, db.ReadKeypoints(id)).first;
    return it->second;
  };
  std::map<ImageId, std::pair<int, int>> verified_and_panoramic;
  for (const PairSummary& pair : db.ReadPairSummaries()) {
    if (selected_set.count(pair.pair_id) == 0) continue;
    const auto [a, b] = ImageIdsFromPairId(pair.pair_id);
    if (images.count(a) == 0 || images.count(b) == 0) continue;
    if (IsVerified(pair.type)) {
      const bool panoramic = pair.type == TwoViewGeometryType::kPanoramic;
      for (ImageId id : {a, b}) {
        ++verified_and_panoramic[id].first;
        verified_and_panoramic[id].second += panoramic ? 1 : 0;
      }
    }
    const int smaller =
        std::min(images[a].num_keypoints, images[b].num_keypoints);
    if (smaller == 0 || pair.num_matches < kCopyFraction * smaller) continue;
    const double unmoved = UnmovedFraction(keypoints_of(a), keypoints_of(b),
                                           db.ReadMatches(pair.pair_id));
    if (unmoved < kCopyFraction) continue;
    copies.Join(a, b);
    for (ImageId id : {a, b}) {
      unmoved_of[id] = std::max(unmoved_of[id], unmoved);
    }
  }

  std::map<ImageId, std::string> reasons;
  // Each copy names the first of its group by name; the first names the
  // second.
  std::map<ImageId, std::vector<ImageId>> groups;
  for (const auto& [id, parent] : copies.members()) {
    groups[copies.Root(id)].push_back(id);
  }
  for (auto& [root, members] : groups) {
    std::sort(members.begin(), members.end(), [&](ImageId x, ImageId y) {
      return images[x].name < images[y].name;
    });
    for (size_t i = 0; i < members.size(); ++i) {
      const ImageId other = members[i == 0 ? 1 : 0];
      reasons[members[i]] = "identical to " + images[other].name + " (" +
                            Percent(unmoved_of[members[i]]) +
                            " of its features at the same pixel)";
    }
  }
  for (const auto& [id, counts] : verified_and_panoramic) {
    if (reasons.count(id) || counts.first == 0 || counts.second < counts.first)
      continue;
    reasons[id] =
        "the camera only rotated about one point (a panorama): no baseline "
        "to triangulate";
  }
  return reasons;
}

}  // namespace vantage
