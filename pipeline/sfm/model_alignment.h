// Aligning two models of one scene that the incremental mapper grew apart
// (a weak link between two parts of a folder): the 3D points they share
// are those triangulated from the same track in both. A similarity
// (scale, rotation, translation) is found by RANSAC on those 3D-3D
// correspondences, samples of three solved by Umeyama's method, and
// judged in pixels: a correspondence is an inlier when the source point,
// mapped into the target, reprojects within the threshold in every
// target image observing it, and the target point, mapped back, in every
// source image. Pixels make the test independent of the models' arbitrary
// scales.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "pipeline/model/reconstruction.h"
#include "pipeline/sfm/track_builder.h"

namespace vantage {

struct Similarity3 {
  double scale = 1;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d Apply(const Eigen::Vector3d& x) const {
    return scale * (rotation * x) + translation;
  }
  // The pose (world to camera) of a camera, moved into the target frame
  // and its camera frame rescaled, so that it sees Apply(x) where it saw x.
  Pose Apply(const Pose& pose) const;
  Similarity3 Inverse() const;
};

// The least-squares similarity taking `source[i]` onto `target[i]`
// (Umeyama's closed form, Eigen); at least three pairs, not collinear.
Similarity3 FitSimilarity(const std::vector<Eigen::Vector3d>& source,
                          const std::vector<Eigen::Vector3d>& target);

// Moves a whole model by `s`: every pose (Similarity3::Apply) and point.
void ApplySimilarity(const Similarity3& s, Reconstruction* reconstruction);

struct ModelAlignmentOptions {
  double max_reprojection_px = 4.0;  // inlier threshold, both ways
  int min_inliers = 15;              // fewer: not aligned
  int iterations = 500;              // RANSAC samples (seeded)
  uint32_t seed = 0;
};

struct ModelAlignment {
  bool aligned = false;
  Similarity3 source_to_target;
  int shared_points = 0;  // 3D-3D correspondences through common tracks
  int inliers = 0;
};

ModelAlignment AlignModels(const Reconstruction& target,
                           const Reconstruction& source, const TrackSet& tracks,
                           const ModelAlignmentOptions& options);

}  // namespace vantage
