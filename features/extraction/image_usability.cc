#include "features/extraction/image_usability.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace vantage {
namespace {

// The shortest side that can hold n keypoints with descriptors of their
// own: a SIFT descriptor covers a 4x4 grid of cells 4 px wide at the finest
// scale, 16x16 px, so n separate keypoints need sqrt(n) * 16 px on a side
// (88 px for 30).
int MinimumSide(int min_keypoints) {
  constexpr double kDescriptorWindowPx = 16;
  return static_cast<int>(std::ceil(
      std::sqrt(static_cast<double>(min_keypoints)) * kDescriptorWindowPx));
}

std::string Percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f%%", 100 * fraction);
  return text;
}

}  // namespace

double GreyContrast(const cv::Mat& image) {
  if (image.empty()) return 0;
  cv::Mat grey;
  if (image.channels() == 1) {
    grey = image;
  } else {
    cv::cvtColor(
        image, grey,
        image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  }
  cv::Scalar mean, stddev;
  cv::meanStdDev(grey, mean, stddev);
  const double range = grey.depth() == CV_16U ? 65535.0 : 255.0;
  return stddev[0] / range;
}

std::string WhyUnusable(int width, int height, const ImageFeatures& features,
                        double contrast, const SiftOptions& options,
                        int min_keypoints) {
  const int found = static_cast<int>(features.keypoints.size());
  if (found >= min_keypoints) return "";
  const std::string count = found == 0
                                ? "no features"
                                : "only " + std::to_string(found) + " features";
  const int min_side = MinimumSide(min_keypoints);
  if (std::min(width, height) < min_side) {
    return "too small for features: " + std::to_string(width) + "x" +
           std::to_string(height) + " px, " + count + " (at least " +
           std::to_string(min_side) + " px on the shorter side)";
  }
  // SIFT keeps a DoG extremum only above contrast_threshold / octave_layers
  // of the grey range, and a DoG response is a fraction of the local
  // contrast; a picture whose grey levels spread (standard deviation) less
  // than twice that has no structure SIFT can see: blank (a lens cap, a
  // black or white frame, fog).
  const double sift_threshold =
      options.contrast_threshold / std::max(1, options.octave_layers);
  if (contrast < 2 * sift_threshold) {
    return count + ": the image is blank (contrast " + Percent(contrast) + ")";
  }
  return count + " (at least " + std::to_string(min_keypoints) +
         " needed to place the image)";
}

}  // namespace vantage
