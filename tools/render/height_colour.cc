#include "tools/render/height_colour.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace vantage {

cv::Vec3b HeightColour(float t) {
  static const cv::Mat lut = [] {
    cv::Mat gray(1, 256, CV_8UC1);
    for (int i = 0; i < 256; ++i) gray.at<uchar>(0, i) = static_cast<uchar>(i);
    cv::Mat colour;
    cv::applyColorMap(gray, colour, cv::COLORMAP_VIRIDIS);
    return colour;
  }();
  const int i = std::clamp(static_cast<int>(t * 255.f), 0, 255);
  return lut.at<cv::Vec3b>(0, i);
}

}  // namespace vantage
