// ExtractSift with a mask: no keypoint on an ignored full-size pixel,
// whether SIFT runs at full size or on a downscaled copy (the mask is
// scaled with nearest neighbour, and keypoints are checked again where
// they land at full size); the cap counts only the keypoints kept; the
// result is deterministic.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "features/extraction/sift_extractor.h"

namespace vantage {
namespace {

// Blobs of random grey levels and sizes: keypoints everywhere.
cv::Mat Blobs(int width, int height) {
  std::mt19937 rng(5);
  cv::Mat image(height, width, CV_8U, cv::Scalar(128));
  std::uniform_int_distribution<int> x(0, width), y(0, height), r(2, 12),
      grey(0, 255);
  for (int i = 0; i < width * height / 150; ++i) {
    cv::circle(image, cv::Point(x(rng), y(rng)), r(rng), cv::Scalar(grey(rng)),
               cv::FILLED, cv::LINE_AA);
  }
  cv::GaussianBlur(image, image, cv::Size(0, 0), 0.8);
  return image;
}

// 255 but for a disc and a one-pixel-wide column, which a downscaled mask
// cannot even represent.
cv::Mat Mask(int width, int height) {
  cv::Mat keep(height, width, CV_8U, cv::Scalar(255));
  cv::circle(keep, cv::Point(width / 3, height / 2), height / 4, cv::Scalar(0),
             cv::FILLED);
  keep.col(width * 3 / 4).setTo(0);
  return keep;
}

int OnIgnoredPixels(const ImageFeatures& features, const cv::Mat& keep) {
  int count = 0;
  for (const Keypoint& kp : features.keypoints) {
    if (keep.at<uint8_t>(static_cast<int>(kp.y), static_cast<int>(kp.x)) == 0) {
      ++count;
    }
  }
  return count;
}

TEST(MaskedExtraction, NoKeypointOnAnIgnoredPixelAtAnyExtractionSize) {
  const cv::Mat image = Blobs(960, 720);
  const cv::Mat keep = Mask(960, 720);
  for (const int max_image_size : {3200, 600, 317}) {
    SiftOptions options;
    options.max_image_size = max_image_size;
    const ImageFeatures all = ExtractSift(image, options);
    const ImageFeatures masked = ExtractSift(image, options, keep);
    EXPECT_GT(OnIgnoredPixels(all, keep), 20) << max_image_size;
    EXPECT_EQ(OnIgnoredPixels(masked, keep), 0) << max_image_size;
    // The rest of the image keeps its features: at least 90% of those the
    // unmasked run found off the mask.
    EXPECT_GE(masked.keypoints.size(),
              0.9 * (all.keypoints.size() - OnIgnoredPixels(all, keep)))
        << max_image_size;
    const ImageFeatures again = ExtractSift(image, options, keep);
    EXPECT_EQ(again.descriptors, masked.descriptors);
  }
}

TEST(MaskedExtraction, TheCapCountsOnlyKeptKeypoints) {
  const cv::Mat image = Blobs(640, 480);
  SiftOptions options;
  options.max_features = 200;
  options.max_orientations = 1;
  const ImageFeatures masked = ExtractSift(image, options, Mask(640, 480));
  EXPECT_EQ(masked.keypoints.size(), 200u);
}

TEST(MaskedExtraction, AMaskOfAnotherSizeIsABug) {
  EXPECT_THROW(ExtractSift(Blobs(64, 48), SiftOptions(), Mask(48, 64)),
               std::invalid_argument);
}

}  // namespace
}  // namespace vantage
