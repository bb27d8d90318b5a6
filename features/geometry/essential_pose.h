// The calibrated branch of VerifyPair (internal to the features library):
// USAC essential matrix, cheirality, refinement and triangulation angle.
#pragma once

#include <opencv2/core.hpp>

#include "features/geometry/two_view_verification.h"
#include "pipeline/model/feature_types.h"

namespace vantage {

// `scaled*` are the normalised points times `focal` (what USAC is given
// with K = diag(focal, focal, 1)), `normalized*` the normalised points,
// one row per match. Fills E, R, t, num_inliers_E and
// triangulation_angle_deg of `geometry` and returns the inlier mask (CV_8U,
// one row per match; empty if no pose was found). USAC's E is refined on
// its inliers (RefineRelativePose), then the inliers are re-selected
// against the refined E (Sampson distance within max_error_px / focal) and
// checked for cheirality again, so the mask and the pose agree.
cv::Mat EstimateEssentialPose(const cv::Mat& scaled1, const cv::Mat& scaled2,
                              const cv::Mat& normalized1,
                              const cv::Mat& normalized2, double focal,
                              const VerificationOptions& options,
                              TwoViewGeometry* geometry);

}  // namespace vantage
