// The cv::UsacParams every USAC call of the verification uses (internal to
// the features library).
#pragma once

#include <opencv2/calib3d.hpp>

#include "features/geometry/two_view_verification.h"

namespace vantage {

enum class UsacModel { kEssential, kFundamental, kHomography };

// The settings OpenCV's cv::USAC_MAGSAC / cv::USAC_ACCURATE flags choose,
// plus our threshold (pixels), confidence, iteration limit and seed. Going
// through cv::UsacParams rather than the flags is what lets the seed and
// max_iterations reach the estimator (the flag overload of
// findEssentialMat fixes both). isParallel stays false: one thread per
// estimate, so the result does not depend on the thread count.
cv::UsacParams MakeUsacParams(const VerificationOptions& options,
                              UsacModel model);

}  // namespace vantage
