// Why an image that decoded fine still cannot take part in a
// reconstruction: too few keypoints to be matched at all, said the way a
// person can act on (a blank picture, a thumbnail) rather than as the
// mapper's "no verified pair" at the end.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "features/extraction/sift_extractor.h"
#include "pipeline/model/feature_types.h"

namespace vantage {

// The standard deviation of the image's grey levels as a fraction of the
// full range (0 for a uniform picture, ~0.2 for a typical photo).
double GreyContrast(const cv::Mat& image);

// Empty if the image has at least `min_keypoints` keypoints; else the
// reason, e.g. "no features: the image is blank (contrast 0.1%)" or "too
// small for features: 48x32 px, only 17 features (at least 88 px on the
// shorter side)". `contrast` is GreyContrast of the image.
std::string WhyUnusable(int width, int height, const ImageFeatures& features,
                        double contrast, const SiftOptions& options,
                        int min_keypoints);

}  // namespace vantage
