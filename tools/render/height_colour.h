// Colours for clouds that have none: a perceptually even map (OpenCV's
// viridis) of the height along the scene's up axis.
#pragma once

#include <opencv2/core.hpp>

namespace vantage {

// t in [0, 1] (clamped); BGR.
cv::Vec3b HeightColour(float t);

}  // namespace vantage
