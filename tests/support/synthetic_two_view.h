// Synthetic two-view scenes with known relative pose for the verification
// tests: 3D points seen by two cameras, pixel noise and outlier matches.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "pipeline/model/feature_types.h"
#include "pipeline/model/types.h"

namespace vantage {
namespace testing_data {

enum class SceneShape {
  kVolume,  // points filling a box 6..12 units in front of camera 1
  kPlane,   // points on one tilted plane about 8 units away
};

struct TwoViewSceneOptions {
  SceneShape shape = SceneShape::kVolume;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();         // x2 = R (x1 - c2)
  Eigen::Vector3d center2 = Eigen::Vector3d(1, 0.1, 0.2);  // in camera 1
  int num_points = 400;
  double noise_px = 0.5;          // Gaussian, per coordinate
  double outlier_fraction = 0.3;  // matches whose image-2 point is random
  double radial_k = 0;            // != 0: SIMPLE_RADIAL cameras with this k
  // Image width in pixels; the height and the focal length are 3/4 of it,
  // so one scene at two widths has the same geometry, its pixels scaled,
  // with the same noise and threshold in pixels.
  int width = 2000;
  uint32_t seed = 1;
};

struct TwoViewScene {
  Camera camera;  // both images
  std::vector<Keypoint> keypoints1, keypoints2;
  std::vector<FeatureMatch> matches;  // match i joins keypoint i to i
  std::vector<bool> is_inlier;        // per match
  Eigen::Matrix3d R;                  // x2 = R x1 + t
  Eigen::Vector3d t;                  // unit length (zero if no baseline)
};

TwoViewScene MakeTwoViewScene(const TwoViewSceneOptions& options);

// Rotation by `degrees` about `axis` (normalised here).
Eigen::Matrix3d Rotation(double degrees, const Eigen::Vector3d& axis);

}  // namespace testing_data
}  // namespace vantage
