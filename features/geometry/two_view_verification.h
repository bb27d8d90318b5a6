// Geometric verification of the matches of one image pair: essential matrix
// by RANSAC when both cameras' intrinsics are known, fundamental matrix
// otherwise, and a homography to label planar or pure-rotation pairs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/model/feature_types.h"
#include "pipeline/model/types.h"

namespace vantage {

// OpenCV USAC configuration used for E, F and H (the settings of OpenCV's
// cv::USAC_MAGSAC and cv::USAC_ACCURATE flags, passed through cv::UsacParams
// so that the seed and the iteration limit reach the estimator).
enum class RobustMethod {
  kMagsac,    // MAGSAC++ scoring with sigma-consensus local optimisation
  kAccurate,  // MSAC scoring with graph-cut local optimisation (GC-RANSAC)
};

// Every gate is in units that hold at any resolution and focal length:
// pixels (keypoint noise is a pixel-sized quantity whatever the sensor),
// inlier counts and ratios, or angles that describe the geometry rather
// than its image (the viewpoint change SIFT tolerates). A pair that is
// geometrically valid but weak is kept and flagged (PairRisk), never
// deleted: the mapper weighs it.
struct VerificationOptions {
  // Fewer inliers than this: rejected. A count, so resolution-free: with
  // 15 inliers a wrong 5-point or 7-point model is vanishingly unlikely to
  // collect them by chance at a 4 px threshold (COLMAP uses the same 15).
  int min_inliers = 15;
  // RANSAC inlier threshold in pixels: SIFT's localisation error is about
  // a pixel at any image size, and 4 px leaves room for residual
  // distortion.
  double max_error_px = 4.0;
  double confidence = 0.9999;  // RANSAC confidence
  int max_iterations = 10000;  // RANSAC iterations at most
  // A homography explaining at least this share of the E/F inliers marks
  // the pair planar (or panoramic when the baseline is negligible).
  double planar_inlier_ratio = 0.8;
  // Panoramic (pure rotation) when the median parallax, the triangulation
  // angle seen as pixels at the image (angle times focal length), is
  // below this: twice the inlier threshold cannot be told from noise.
  double min_parallax_px = 8.0;
  // A calibrated pair whose refined rotation is less certain than this,
  // as pixels at the image (standard deviation times focal length), is
  // flagged kRiskUncertainPose: the pose's own uncertainty could move a
  // correspondence across the inlier threshold, so the inliers are not
  // pinned down. The same threshold as the RANSAC one, so it scales with
  // it. (On fountain-P11, pairs above it were off by 1..20 degrees.)
  double max_rotation_std_px = 4.0;
  // A calibrated pair whose viewing directions are further apart than this
  // (degrees) is flagged kRiskWideViewpoint. SIFT is not affine-invariant:
  // beyond ~75 degrees of foreshortening (a patch shrunk to a quarter) few
  // features survive and their positions shift together, so the pose is
  // off by more than its covariance says (fountain-P11 0000-0008, 85 deg
  // apart: 0.60 deg off with a standard deviation of 0.05 deg). An angle of
  // the geometry, the same at any resolution.
  double max_viewing_angle_deg = 75;
  // With an intrinsics prior (EXIF), the pair is also fitted with a
  // fundamental matrix; when E (5 degrees of freedom) explains fewer than
  // this share of the matches F (7) explains, the prior does not fit the
  // data: the pair is verified with F and flagged kRiskCalibrationMismatch
  // (COLMAP's min_E_F_inlier_ratio).
  double min_e_f_inlier_ratio = 0.95;
  // A model counts only if random matches would give as many inliers less
  // often than this (the a-contrario number of false alarms, see
  // chance_inliers.h): the test that makes an inlier count mean the same
  // at any resolution, since a pixel band covers more of a small image.
  double max_false_alarms = 1.0;
  uint64_t seed = 0;  // RANSAC seed; same seed, same result
  RobustMethod method = RobustMethod::kMagsac;  // USAC variant

  std::string Check() const;
};

// How far the intrinsics handed to VerifyPair are trusted.
enum class CalibrationTrust {
  kGiven,  // the user's: E only
  kPrior,  // EXIF-derived: E and F, the prior checked against the data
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
                           const VerificationOptions& options,
                           CalibrationTrust trust = CalibrationTrust::kGiven);

}  // namespace vantage
