#include "features/geometry/usac_params.h"

namespace vantage {

cv::UsacParams MakeUsacParams(const VerificationOptions& options,
                              UsacModel model) {
  cv::UsacParams params;
  params.threshold = options.max_error_px;
  params.confidence = options.confidence;
  params.maxIterations = options.max_iterations;
  params.randomGeneratorState = static_cast<int>(options.seed % 2147483647u);
  params.isParallel = false;
  params.sampler = cv::SAMPLING_UNIFORM;
  params.neighborsSearch = cv::NEIGH_GRID;
  const bool homography = model == UsacModel::kHomography;
  switch (options.method) {
    case RobustMethod::kMagsac:  // what the cv::USAC_MAGSAC flag sets
      params.score = cv::SCORE_METHOD_MAGSAC;
      params.loMethod = cv::LOCAL_OPTIM_SIGMA;
      params.loSampleSize = homography ? 75 : 50;
      params.loIterations = homography ? 15 : 10;
      break;
    case RobustMethod::kAccurate:  // what cv::USAC_ACCURATE sets
      params.score = cv::SCORE_METHOD_MSAC;
      params.loMethod = cv::LOCAL_OPTIM_GC;
      params.loSampleSize = 20;
      params.loIterations = 25;
      break;
  }
  return params;
}

}  // namespace vantage
