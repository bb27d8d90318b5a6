// Test helpers for the Strecha sets in VANTAGE_SHARED_DATASETS: intrinsics
// from K.txt, ground-truth poses from gt/*.camera, and SIFT features
// extracted once per test process (reduced size, so the suites stay fast).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pipeline/model/feature_types.h"
#include "pipeline/model/types.h"

namespace vantage {
namespace testing_data {

// Folder of a Strecha set ("fountain-P11"), and whether it is on disk.
std::string StrechaDir(const std::string& set);
bool HaveStrecha(const std::string& set);

// PINHOLE camera (fx, fy, cx, cy) from the set's K.txt, 3072 x 2048.
Camera StrechaCamera(const std::string& set);

// Ground truth of one image: x_cam = R^T (X - C).
struct GroundTruthPose {
  Eigen::Matrix3d R_cam_to_world;
  Eigen::Vector3d center;
};
GroundTruthPose StrechaPose(const std::string& set, int image);

// Relative motion x2 = R x1 + t (|t| = 1) from the ground truth of two
// images: R = R2^T R1, t ~ R2^T (C1 - C2).
void GroundTruthRelativePose(const GroundTruthPose& pose1,
                             const GroundTruthPose& pose2, Eigen::Matrix3d* R,
                             Eigen::Vector3d* t);

// Features of images/NNNN.jpg of a set, extracted with the default
// SiftOptions except the size and the feature cap; cached for the life of
// the process. Extracts the uncached ones of `images` on two threads.
std::vector<const ImageFeatures*> StrechaFeatures(
    const std::string& set, const std::vector<int>& images, int max_image_size,
    int max_features);

// What the real-data tests use: a third of the pixels and half the
// features of the defaults keep the suites to seconds, and every pair of
// fountain-P11 that verifies with 40+ inliers is still within 0.35 deg.
constexpr int kTestImageSize = 1600;
constexpr int kTestMaxFeatures = 4096;

// Angle of a rotation matrix, and between two directions, in degrees.
double RotationAngleDeg(const Eigen::Matrix3d& R);
double AngleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace testing_data
}  // namespace vantage
