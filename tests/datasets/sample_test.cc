// The embedded sample (datasets/sample/fountain-P11) against the full-size
// set it was made from: same poses, intrinsics scaled, images resized.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "datasets/ground_truth.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kSample = std::string(VANTAGE_SAMPLE_DIR) + "/fountain-P11";
const std::string kFull =
    std::string(VANTAGE_SHARED_DATASETS) + "/strecha/fountain-P11";

TEST(SampleTest, SampleIsComplete) {
  const GroundTruth truth = ReadStrechaGroundTruth(kSample + "/gt");
  ASSERT_EQ(truth.size(), 11u);
  const Eigen::Matrix3d K = ReadKMatrix(kSample + "/K.txt");
  EXPECT_NEAR(K(0, 0), 2759.48 / 3, 1e-9);
  for (const auto& [name, camera] : truth) {
    EXPECT_EQ(camera.K, K) << name;
    EXPECT_EQ(camera.width, 1024);
    EXPECT_EQ(camera.height, 683);
    const cv::Mat image = cv::imread(kSample + "/images/" + name);
    ASSERT_FALSE(image.empty()) << name;
    EXPECT_EQ(image.cols, 1024);
    EXPECT_EQ(image.rows, 683);
  }
}

TEST(SampleTest, SampleMatchesTheFullSizeSet) {
  if (!fs::exists(kFull + "/gt")) {
    GTEST_SKIP() << kFull << " not found (the shared datasets are absent)";
  }
  const GroundTruth full = ReadStrechaGroundTruth(kFull + "/gt");
  const GroundTruth sample = ReadStrechaGroundTruth(kSample + "/gt");
  ASSERT_EQ(full.size(), sample.size());
  const double sx = 1024.0 / 3072, sy = 683.0 / 2048;
  for (const auto& [name, camera] : full) {
    SCOPED_TRACE(name);
    const GroundTruthCamera& small = sample.at(name);
    EXPECT_EQ(small.pose.world_to_camera, camera.pose.world_to_camera);
    EXPECT_EQ(small.pose.center, camera.pose.center);
    EXPECT_LT((small.K - ScaleIntrinsics(camera.K, sx, sy)).norm(), 1e-12);
    // The pixels are the full image, area-averaged: the JPEG at quality 90
    // differs from a fresh resize by 1.3 to 2.2 grey levels on average; a
    // shifted, cropped or wrongly scaled image by far more.
    const cv::Mat original = cv::imread(kFull + "/images/" + name);
    cv::Mat resized;
    cv::resize(original, resized, cv::Size(1024, 683), 0, 0, cv::INTER_AREA);
    const cv::Mat stored = cv::imread(kSample + "/images/" + name);
    ASSERT_EQ(stored.size(), resized.size());
    cv::Mat absdiff;
    cv::absdiff(stored, resized, absdiff);
    const cv::Scalar diff = cv::mean(absdiff);
    for (int c = 0; c < 3; ++c) EXPECT_LT(diff[c], 3.0) << "channel " << c;
  }
}

}  // namespace
}  // namespace vantage
