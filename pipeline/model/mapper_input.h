// What the mappers need from the workspace, as plain data:
// cameras (intrinsics priors), images with their keypoints, and the
// verified two-view geometry of each image pair.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "pipeline/model/feature_types.h"
#include "pipeline/model/types.h"

namespace vantage {

struct MapperImage {
  ImageId image_id = 0;
  std::string name;
  CameraId camera_id = 0;
  std::vector<Keypoint> keypoints;
};

struct MapperPair {
  ImageId image_id1 = 0;  // image_id1 < image_id2
  ImageId image_id2 = 0;
  TwoViewGeometry geometry;  // inlier_matches index the two keypoint lists
};

struct MapperInput {
  std::map<CameraId, Camera> cameras;
  // Whether each camera's focal length is trusted (given or from EXIF).
  std::map<CameraId, bool> prior_focal_known;
  // Whether each camera's intrinsics were given by the user (--intrinsics):
  // a calibration, not a prior to check against the data.
  std::map<CameraId, bool> calibration_given;
  std::vector<MapperImage> images;  // sorted by image id
  std::vector<MapperPair> pairs;    // verified pairs only
};

// Whether the camera's focal length is given or trusted (EXIF, or measured
// by the focal check) rather than a guess.
inline bool FocalLengthTrusted(const MapperInput& input, CameraId camera) {
  const auto known = input.prior_focal_known.find(camera);
  const auto given = input.calibration_given.find(camera);
  return (known != input.prior_focal_known.end() && known->second) ||
         (given != input.calibration_given.end() && given->second);
}

}  // namespace vantage
