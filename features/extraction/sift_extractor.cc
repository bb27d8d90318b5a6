#include "features/extraction/sift_extractor.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "pipeline/base/error.h"

namespace vantage {
namespace {

// cv::SIFT doubles the image for its first octave with a half-pixel-centred
// resize but halves the keypoint coordinates without undoing that centring,
// so every keypoint it reports sits 0.25 px right of and below the true
// extremum (in the pixels it was given, at every octave). The tests measure
// it: a synthetic blob, and fountain detected at half size against full
// size (mean offset 0.003 px with this correction, 0.25 px without). With
// OpenCV's centres at integers and ours at +0.5:
const float kOpenCvToCentreHalf = 0.5f - 0.25f;

// COLMAP's scale for RootSIFT bytes (FeatureDescriptorsToUnsignedByte):
// 512 * v, rounded, capped at 255. A RootSIFT entry is sqrt of an L1
// share, and after SIFT's 0.2 clipping the largest share seen on real
// photos is ~0.13 (~182 after scaling on fountain); only a patch with
// four or fewer equal bins could reach the cap.
const float kDescriptorScale = 512.0f;

constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;

// Strongest first; ties broken by position, size and angle so that the
// order (and which keypoints survive the cap) never depends on the order
// OpenCV's threads returned them in. Orientations of one location (same
// response, position, size and octave) end up next to each other, in
// increasing angle.
bool StrongerThan(const cv::KeyPoint& a, const cv::KeyPoint& b) {
  return std::make_tuple(-a.response, a.pt.y, a.pt.x, a.size, a.octave,
                         a.angle) < std::make_tuple(-b.response, b.pt.y, b.pt.x,
                                                    b.size, b.octave, b.angle);
}

// cv::SIFT reports every orientation peak of a location as a keypoint of
// its own, identical but for the angle.
bool SameLocation(const cv::KeyPoint& a, const cv::KeyPoint& b) {
  return a.pt == b.pt && a.size == b.size && a.octave == b.octave &&
         a.response == b.response;
}

// Indices into `keypoints` of the strongest `max_locations` locations, each
// with at most `max_orientations` of its orientations. cv::SIFT does not
// report which peak of the orientation histogram was the highest, so the
// orientations kept are the first in angle order: deterministic, and on
// fountain over 97% of locations have at most two anyway.
std::vector<int> StrongestLocations(const std::vector<cv::KeyPoint>& keypoints,
                                    int max_locations, int max_orientations) {
  std::vector<int> order(keypoints.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&keypoints](int a, int b) {
    return StrongerThan(keypoints[a], keypoints[b]);
  });
  std::vector<int> kept;
  kept.reserve(std::min(order.size(),
                        static_cast<size_t>(max_locations) * max_orientations));
  int locations = 0;
  int orientations = 0;
  for (size_t i = 0; i < order.size(); ++i) {
    if (i == 0 || !SameLocation(keypoints[order[i]], keypoints[order[i - 1]])) {
      if (locations == max_locations) break;
      ++locations;
      orientations = 0;
    }
    if (orientations++ < max_orientations) kept.push_back(order[i]);
  }
  return kept;
}

cv::Mat GreyForExtraction(const cv::Mat& image, int max_image_size) {
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }
  const int longest = std::max(image.cols, image.rows);
  if (longest <= max_image_size) return grey;
  // As COLMAP: the longest side becomes max_image_size exactly, the other
  // is rounded down, and keypoints are mapped back with per-axis factors.
  const double factor = static_cast<double>(max_image_size) / longest;
  const cv::Size size(std::max(1, static_cast<int>(image.cols * factor)),
                      std::max(1, static_cast<int>(image.rows * factor)));
  cv::Mat small;
  cv::resize(grey, small, size, 0, 0, cv::INTER_AREA);
  return small;
}

// OpenCV's descriptor rows hold round(512 * u) (capped at 255) of the
// clipped, L2-normalised SIFT vector u, as floats. RootSIFT is taken from
// those: L1 shares do not depend on the 512 scale.
void ConvertDescriptor(const float* in, bool root_sift, uint8_t* out) {
  double l1 = 0;
  for (int c = 0; c < 128; ++c) l1 += in[c];
  for (int c = 0; c < 128; ++c) {
    float value = in[c];  // already 512 * u, rounded
    if (root_sift) {
      // A flat patch has no gradients: its descriptor stays zero.
      value = l1 > 0
                  ? kDescriptorScale * static_cast<float>(std::sqrt(in[c] / l1))
                  : 0.0f;
    }
    out[c] = static_cast<uint8_t>(
        std::min(255.0f, std::round(std::max(0.0f, value))));
  }
}

// The mask at the size SIFT sees: nearest neighbour, so that it stays 0 or
// 255 (each pixel takes the value of the full-size pixel at its centre).
// cv::SIFT drops a detection whose (rounded) position is zero in it before
// describing it; Kept() below has the last word at full size.
cv::Mat MaskForExtraction(const cv::Mat& keep, const cv::Size& size) {
  if (keep.empty() || keep.size() == size) return keep;
  cv::Mat small;
  cv::resize(keep, small, size, 0, 0, cv::INTER_NEAREST);
  return small;
}

// Whether the full-resolution pixel holding (x, y) (centres at +0.5) is
// kept. Checked again after mapping back, because a downscaled mask's
// pixel covers several full-size ones and a keypoint on its edge may land
// on an ignored one.
bool Kept(const cv::Mat& keep, float x, float y) {
  if (keep.empty()) return true;
  const int col = std::clamp(static_cast<int>(std::floor(x)), 0, keep.cols - 1);
  const int row = std::clamp(static_cast<int>(std::floor(y)), 0, keep.rows - 1);
  return keep.at<uint8_t>(row, col) != 0;
}

}  // namespace

std::array<uint8_t, 3> ColourAt(const cv::Mat& image, float x, float y) {
  // x, y have pixel centres at +0.5: the pixel containing them is floor().
  const int col =
      std::clamp(static_cast<int>(std::floor(x)), 0, image.cols - 1);
  const int row =
      std::clamp(static_cast<int>(std::floor(y)), 0, image.rows - 1);
  if (image.channels() == 1) {
    const uint8_t grey = image.at<uint8_t>(row, col);
    return {grey, grey, grey};
  }
  const cv::Vec3b& bgr = image.at<cv::Vec3b>(row, col);
  return {bgr[2], bgr[1], bgr[0]};
}

std::string SiftOptions::Check() const {
  // Written as !(x > 0) so that NaN is rejected too.
  if (max_features <= 0) return "max_features must be positive";
  if (max_orientations < 1) return "max_orientations must be at least 1";
  if (max_image_size < 16) return "max_image_size must be at least 16 px";
  if (octave_layers < 1) return "octave_layers must be at least 1";
  if (!(contrast_threshold > 0)) return "contrast_threshold must be positive";
  if (!(edge_threshold > 0)) return "edge_threshold must be positive";
  if (!(sigma > 0)) return "sigma must be positive";
  return "";
}

ImageFeatures ExtractSift(const cv::Mat& image, const SiftOptions& options,
                          const cv::Mat& keep) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("invalid SIFT options: " + problem);
  if (image.empty() || image.depth() != CV_8U ||
      (image.channels() != 1 && image.channels() != 3)) {
    throw std::invalid_argument("ExtractSift: image must be 8-bit grey or BGR");
  }
  if (!keep.empty() &&
      (keep.type() != CV_8UC1 || keep.size() != image.size())) {
    throw std::invalid_argument(
        "ExtractSift: the mask must be 8-bit grey of the image's size");
  }
  const cv::Mat grey = GreyForExtraction(image, options.max_image_size);
  const float scale_x = static_cast<float>(image.cols) / grey.cols;
  const float scale_y = static_cast<float>(image.rows) / grey.rows;

  // nfeatures = 0: OpenCV's own cap sorts with nth_element, whose ties
  // depend on thread order; the cap is applied below instead.
  const cv::Ptr<cv::SIFT> sift =
      cv::SIFT::create(0, options.octave_layers, options.contrast_threshold,
                       options.edge_threshold, options.sigma);
  // One pass: describing every detection and dropping the weakest costs
  // less than a second pass for the kept ones, which rebuilds the pyramid
  // (measured on fountain: ~15.6k detections, 8192 kept).
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  sift->detectAndCompute(grey, MaskForExtraction(keep, grey.size()), keypoints,
                         descriptors);
  if (descriptors.rows != static_cast<int>(keypoints.size()) ||
      (descriptors.rows > 0 &&
       (descriptors.type() != CV_32F || descriptors.cols != 128))) {
    throw std::logic_error("ExtractSift: unexpected cv::SIFT descriptors");
  }
  if (!keep.empty()) {
    // Where a keypoint lands at full size decides, whatever the scaling:
    // those on an ignored full-size pixel go before the cap is applied.
    std::vector<cv::KeyPoint> kept;
    cv::Mat kept_descriptors;
    for (size_t i = 0; i < keypoints.size(); ++i) {
      const cv::KeyPoint& kp = keypoints[i];
      if (Kept(keep, (kp.pt.x + kOpenCvToCentreHalf) * scale_x,
               (kp.pt.y + kOpenCvToCentreHalf) * scale_y)) {
        kept.push_back(kp);
        kept_descriptors.push_back(descriptors.row(static_cast<int>(i)));
      }
    }
    keypoints.swap(kept);
    descriptors = kept_descriptors;
  }
  const std::vector<int> order = StrongestLocations(
      keypoints, options.max_features, options.max_orientations);

  ImageFeatures features;
  features.keypoints.reserve(order.size());
  features.descriptors.resize(static_cast<Eigen::Index>(order.size()), 128);
  for (size_t i = 0; i < order.size(); ++i) {
    const cv::KeyPoint& kp = keypoints[order[i]];
    Keypoint out;
    out.x = (kp.pt.x + kOpenCvToCentreHalf) * scale_x;
    out.y = (kp.pt.y + kOpenCvToCentreHalf) * scale_y;
    out.scale = kp.size * 0.5f * (scale_x + scale_y);
    // cv::KeyPoint::angle is in degrees, from +x towards +y (clockwise on
    // screen); kept in that sense, in radians in [0, 2 pi).
    out.orientation = static_cast<float>(kp.angle * kRadiansPerDegree);
    out.color = ColourAt(image, out.x, out.y);
    features.keypoints.push_back(out);
    ConvertDescriptor(descriptors.ptr<float>(order[i]), options.root_sift,
                      features.descriptors.row(i).data());
  }
  return features;
}

}  // namespace vantage
