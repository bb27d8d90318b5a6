// A camera pose as a ground-truth file states it: the rotation from world to
// camera and the camera centre. The dataset readers (datasets/) produce it
// and the evaluation of a model against the truth (datasets/evaluation.h)
// and `vantage inspect --compare` consume it, so it sits with the data model.
#pragma once

#include <Eigen/Core>

namespace vantage {

struct GroundTruthPose {
  Eigen::Matrix3d world_to_camera = Eigen::Matrix3d::Identity();
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
};

}  // namespace vantage
