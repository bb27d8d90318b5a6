// A MapperInput made from a synthetic scene with known truth, for the
// mapper's tests and tools/bench-large: every observation becomes a
// keypoint, pairs of images that share enough points get their true
// correspondences as verified inliers, plus a share of wrong ones. No
// relative poses: the mapper estimates what verification would have.
#pragma once

#include <map>
#include <string>

#include "datasets/evaluation.h"
#include "datasets/synthetic_scene.h"
#include "pipeline/model/mapper_input.h"

namespace vantage {

struct SyntheticMapperData {
  SyntheticScene scene;
  MapperInput input;
  std::map<std::string, GroundTruthPose> truth;  // by image name
};

// Pairs sharing fewer than `min_shared` points are left out (verification
// would not have believed them).
SyntheticMapperData MakeSyntheticMapperInput(
    const SyntheticSceneOptions& options, double wrong_match_fraction,
    uint32_t seed = 5, int min_shared = 30);

// Appends `other` to `input` with ids shifted past input's and names
// prefixed: no pair links the two, so they are two parts of one folder.
void AppendDisjointScene(const MapperInput& other, const std::string& prefix,
                         MapperInput* input);

}  // namespace vantage
