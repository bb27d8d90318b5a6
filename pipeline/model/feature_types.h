// Plain data the feature stages exchange and the workspace stores:
// keypoints with colour, SIFT descriptors, matches and verified two-view
// geometry. No OpenCV types here, so every stage can include it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vantage {

struct Keypoint {
  float x = 0, y = 0;     // full-resolution pixel coordinates (centre of
                          // the top-left pixel is 0.5, 0.5 as in COLMAP)
  float scale = 0;        // SIFT size in full-resolution pixels
  float orientation = 0;  // radians
  std::array<uint8_t, 3> color{{0, 0, 0}};  // RGB at the keypoint
};

// One row of 128 bytes per keypoint: RootSIFT (L1-normalised, square-
// rooted) scaled to 0..255 and rounded, as COLMAP stores it.
using Descriptors =
    Eigen::Matrix<uint8_t, Eigen::Dynamic, 128, Eigen::RowMajor>;

struct ImageFeatures {
  std::vector<Keypoint> keypoints;
  Descriptors descriptors;  // keypoints.size() rows
};

struct FeatureMatch {
  uint32_t idx1 = 0;  // keypoint index in the first image
  uint32_t idx2 = 0;  // keypoint index in the second image
  bool operator==(const FeatureMatch& o) const {
    return idx1 == o.idx1 && idx2 == o.idx2;
  }
};

enum class TwoViewGeometryType {
  kUndefined = 0,
  kDegenerate = 1,    // too few inliers for any model
  kCalibrated = 2,    // essential matrix (intrinsics known)
  kUncalibrated = 3,  // fundamental matrix
  kPlanar = 4,        // a homography explains the matches (plane)
  kPanoramic = 5,     // a homography with no baseline (pure rotation)
};

const char* ToString(TwoViewGeometryType type);
// A model explains the matches: calibrated, uncalibrated, planar or
// panoramic (not undefined or degenerate).
bool IsVerified(TwoViewGeometryType type);

// Why a pair was not verified (type kDegenerate); counted in report.json.
enum class PairRejection {
  kNone = 0,              // verified, or not tried
  kTooFewMatches = 1,     // fewer descriptor matches than the inliers needed
  kTooFewInliers = 2,     // no model (E, F or H) explained enough matches
  kUndeterminedPose = 3,  // an E, but its pose is not determined by the
                          // inliers (rank-deficient covariance, cheirality)
  kChanceInliers = 4,     // as many inliers as random matches would give
                          // (VerificationOptions::max_false_alarms)
};

const char* ToString(PairRejection rejection);

// Why a verified pair is weaker evidence than its inlier count says. Such
// pairs are kept (their matches make tracks) and the mapper down-weights
// them when it ranks initial pairs and next images. A bit set.
enum PairRisk : uint32_t {
  kRiskNone = 0,
  // The refined rotation is less certain, in pixels at the image, than the
  // inlier threshold: the inlier set itself may be wrong.
  kRiskUncertainPose = 1,
  // The optical axes are further apart than SIFT's foreshortening limit:
  // the surviving features may shift together and bias the pose.
  kRiskWideViewpoint = 2,
  // The intrinsics prior explains markedly fewer matches than a
  // fundamental matrix: the pair was verified with F instead.
  kRiskCalibrationMismatch = 4,
  // The correspondences were not matched but chained through other pairs'
  // tracks (track closure, pipeline/stages/track_closure_pairs.h): views
  // further apart, correspondences carried over several matches. On
  // bonsai such pairs' rotations were 3x less accurate than matched ones'
  // (0.41 against 0.14 degrees median).
  kRiskChained = 8,
};

// The names of the set bits, joined by '+' ("none" when none is set).
std::string RiskNames(uint32_t risks);

struct TwoViewGeometry {
  TwoViewGeometryType type = TwoViewGeometryType::kUndefined;
  std::vector<FeatureMatch> inlier_matches;  // of the chosen model
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  // E and, with known intrinsics, H act on normalised (undistorted) image
  // coordinates; F and H without intrinsics act on pixels. x2 ~ H x1.
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  // Relative pose of the second camera, x2 = R x1 + t, |t| = 1; set when
  // the type is kCalibrated (or planar/panoramic with known intrinsics).
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  bool has_relative_pose = false;
  int num_inliers_E = 0;
  int num_inliers_F = 0;
  int num_inliers_H = 0;
  double triangulation_angle_deg = 0;  // median, when the pose is known
  // Standard deviation of R from the refinement's covariance (degrees),
  // and the same angle as pixels at the image (times the focal length):
  // the resolution-independent measure the verification judges. Infinite
  // when the pose is undetermined. Only the pixel value is stored.
  double rotation_std_deg = 0;
  double rotation_std_px = 0;
  PairRejection rejection = PairRejection::kNone;  // when kDegenerate
  uint32_t risks = kRiskNone;                      // PairRisk bits
};

}  // namespace vantage
