// Geometric verification of the matches of one image pair: essential matrix
// by RANSAC when both cameras' intrinsics are known, fundamental matrix
// otherwise, and a homography to label planar or pure-rotation pairs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "features/feature_types.h"
#include "pipeline/model/types.h"

namespace vantage {

// OpenCV USAC configuration used for E, F and H (the settings of OpenCV's
// cv::USAC_MAGSAC and cv::USAC_ACCURATE flags, passed through cv::UsacParams
// so that the seed and the iteration limit reach the estimator).
enum class RobustMethod {
  kMagsac,    // MAGSAC++ scoring with sigma-consensus local optimisation
  kAccurate,  // MSAC scoring with graph-cut local optimisation (GC-RANSAC)
};

struct VerificationOptions {
  int min_inliers = 15;        // fewer inliers: the pair is rejected
  double max_error_px = 4.0;   // RANSAC inlier threshold in pixels
  double confidence = 0.9999;  // RANSAC confidence
  int max_iterations = 10000;  // RANSAC iterations at most
  // A homography explaining at least this share of the E/F inliers marks
  // the pair planar (or panoramic when the baseline is negligible).
  double planar_inlier_ratio = 0.8;
  double min_triangulation_angle_deg = 1.0;  // below: panoramic
  // A calibrated pair whose refined rotation is less certain than this
  // (standard deviation from the covariance, degrees) is rejected: its
  // geometry is not pinned down by its inliers, and on fountain-P11 such
  // pairs (wide baselines, 15..30 inliers) were off by 1..20 degrees.
  double max_rotation_std_deg = 0.1;
  // A calibrated pair whose viewing directions are further apart than this
  // (degrees) is rejected. SIFT is not affine-invariant: under that much
  // foreshortening few features survive, and their positions shift
  // together, so the pose is off by more than its covariance says. On
  // fountain-P11 at full size, 0000-0008 (85 deg apart, 88 inliers) came
  // out 0.60 deg off with a standard deviation of 0.05 deg; every pair
  // under 70 deg was within 0.15 deg.
  double max_viewing_angle_deg = 75;
  uint64_t seed = 0;  // RANSAC seed; same seed, same result
  RobustMethod method = RobustMethod::kMagsac;  // USAC variant

  std::string Check() const;
};

// `camera1`/`camera2` may be null (intrinsics unknown -> fundamental
// matrix). Deterministic for a given seed, whatever the thread count.
// Throws InputError if options.Check() fails and std::invalid_argument for
// a match index outside the keypoints or a camera with the wrong number of
// parameters (caller bugs).
TwoViewGeometry VerifyPair(const std::vector<Keypoint>& keypoints1,
                           const std::vector<Keypoint>& keypoints2,
                           const std::vector<FeatureMatch>& matches,
                           const Camera* camera1, const Camera* camera2,
                           const VerificationOptions& options);

}  // namespace vantage
