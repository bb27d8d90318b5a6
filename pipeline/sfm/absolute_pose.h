// Absolute pose of a new image from 2D-3D correspondences: P3P-family
// minimal solver inside OpenCV's USAC RANSAC (seeded, so deterministic),
// in normalised coordinates so every camera model is handled alike.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "pipeline/model/types.h"

namespace vantage {

struct AbsolutePoseOptions {
  double max_error_px = 8.0;      // RANSAC inlier threshold
  int min_inliers = 30;           // fewer: the image is not registered
  double min_inlier_ratio = 0.2;  // of the correspondences
  int max_iterations = 10000;
  double confidence = 0.9999;
  int seed = 0;
  std::string Check() const;
};

struct AbsolutePoseResult {
  bool success = false;
  Pose pose;                    // world to camera
  std::vector<size_t> inliers;  // indices into the correspondences
  std::string failure;          // why not, when !success
};

AbsolutePoseResult EstimateAbsolutePose(
    const Camera& camera, const std::vector<Eigen::Vector2d>& pixels,
    const std::vector<Eigen::Vector3d>& points,
    const AbsolutePoseOptions& options);

}  // namespace vantage
