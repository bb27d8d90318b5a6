// Accuracy of estimated camera poses against ground truth: a similarity
// (Umeyama) aligns the estimated centres onto the true ones, then each
// image's rotation error (degrees) and centre error (world units) follow.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pipeline/model/ground_truth_pose.h"
#include "pipeline/model/reconstruction.h"
#include "pipeline/model/types.h"

namespace vantage {

struct ImagePoseError {
  std::string name;
  double rotation_deg = 0;
  double position = 0;  // in ground-truth units
};

struct PoseEvaluation {
  std::vector<ImagePoseError> images;  // in name order
  std::vector<std::string> missing;    // ground truth with no estimate
  double scale = 1;                    // of the aligning similarity
  // The similarity itself: maps estimated world points onto true ones.
  Eigen::Matrix4d similarity = Eigen::Matrix4d::Identity();
  double median_rotation_deg = 0, max_rotation_deg = 0;
  double median_position = 0, max_position = 0;
  double scene_extent = 0;  // largest distance between true centres
};

// The registered images' poses of a model, keyed by name: what
// EvaluatePoses compares.
std::map<std::string, Pose> RegisteredPosesByName(const Reconstruction& model);

// `estimated` and `truth` are keyed by image name; at least three common
// images are needed for the alignment (nullopt otherwise).
std::optional<PoseEvaluation> EvaluatePoses(
    const std::map<std::string, Pose>& estimated,
    const std::map<std::string, GroundTruthPose>& truth);

}  // namespace vantage
