#include "datasets/synthetic_mapper_input.h"

#include <random>

namespace vantage {

SyntheticMapperData MakeSyntheticMapperInput(
    const SyntheticSceneOptions& options, double wrong_match_fraction,
    uint32_t seed, int min_shared) {
  SyntheticMapperData d;
  d.scene = SynthesizeScene(options);
  const Reconstruction& noisy = d.scene.initial;
  std::mt19937 rng(seed);
  for (const auto& [id, camera] : noisy.cameras()) {
    d.input.cameras[id] = camera;
    d.input.prior_focal_known[id] = true;
  }
  std::map<Point3DId, std::vector<std::pair<ImageId, uint32_t>>> seen_by;
  for (const auto& [id, image] : noisy.images()) {
    MapperImage mi;
    mi.image_id = id;
    mi.name = "synthetic_" + std::to_string(id) + ".png";
    mi.camera_id = image.camera_id;
    for (uint32_t k = 0; k < image.observations.size(); ++k) {
      const Observation& obs = image.observations[k];
      Keypoint kp;
      kp.x = static_cast<float>(obs.xy.x());
      kp.y = static_cast<float>(obs.xy.y());
      kp.color = {200, 100, 50};
      mi.keypoints.push_back(kp);
      seen_by[obs.point3d_id].emplace_back(id, k);
    }
    d.input.images.push_back(mi);
    const Image& truth_image = d.scene.truth.image(id);
    d.truth[mi.name] = {truth_image.pose.Rotation(), truth_image.pose.Center()};
  }
  std::map<std::pair<ImageId, ImageId>, std::vector<FeatureMatch>> pairs;
  for (const auto& [pid, views] : seen_by) {
    for (size_t a = 0; a < views.size(); ++a) {
      for (size_t b = a + 1; b < views.size(); ++b) {
        pairs[{views[a].first, views[b].first}].push_back(
            {views[a].second, views[b].second});
      }
    }
  }
  for (auto& [ids, matches] : pairs) {
    if (matches.size() < static_cast<size_t>(min_shared)) continue;
    const size_t n1 = d.input.images[ids.first - 1].keypoints.size();
    const size_t n2 = d.input.images[ids.second - 1].keypoints.size();
    const size_t wrong =
        static_cast<size_t>(wrong_match_fraction * matches.size());
    for (size_t i = 0; i < wrong; ++i) {
      matches.push_back({static_cast<uint32_t>(rng() % n1),
                         static_cast<uint32_t>(rng() % n2)});
    }
    MapperPair pair;
    pair.image_id1 = ids.first;
    pair.image_id2 = ids.second;
    pair.geometry.type = TwoViewGeometryType::kCalibrated;
    pair.geometry.inlier_matches = matches;
    d.input.pairs.push_back(pair);
  }
  return d;
}

void AppendDisjointScene(const MapperInput& other, const std::string& prefix,
                         MapperInput* input) {
  const ImageId offset = static_cast<ImageId>(input->images.size());
  for (const auto& [id, camera] : other.cameras) {
    Camera c = camera;
    c.camera_id += offset;
    input->cameras[c.camera_id] = c;
    input->prior_focal_known[c.camera_id] = true;
  }
  for (MapperImage mi : other.images) {
    mi.image_id += offset;
    mi.camera_id += offset;
    mi.name = prefix + mi.name;
    input->images.push_back(mi);
  }
  for (MapperPair pair : other.pairs) {
    pair.image_id1 += offset;
    pair.image_id2 += offset;
    input->pairs.push_back(pair);
  }
}

}  // namespace vantage
