// The tent-filter resize that follows the warp (FreeImage's bilinear
// rescale, as COLMAP uses it): interpolation when enlarging, a filter over
// each output pixel's footprint when shrinking.
#include "pipeline/undistort/tent_resize.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vantage {
namespace {

TEST(TentResize, KeepsAConstantImageConstant) {
  const cv::Mat grey(37, 53, CV_8UC3, cv::Scalar(17, 130, 250));
  for (const cv::Size size : {cv::Size(80, 61), cv::Size(20, 15),
                              cv::Size(53, 90), cv::Size(53, 37)}) {
    const cv::Mat out = TentResize(grey, size);
    ASSERT_EQ(out.size(), size);
    EXPECT_EQ(cv::norm(out, cv::Mat(size, CV_8UC3, cv::Scalar(17, 130, 250)),
                       cv::NORM_INF),
              0);
  }
}

// Enlarging a ramp gives the ramp at the new pixel centres: linear
// interpolation between the old ones (clamped at the ends).
TEST(TentResize, EnlargingInterpolatesLinearlyBetweenPixelCentres) {
  cv::Mat ramp(1, 50, CV_8UC1);
  for (int x = 0; x < 50; ++x) ramp.at<uint8_t>(0, x) = 4 * x;
  const cv::Mat out = TentResize(ramp, cv::Size(75, 1));
  for (int u = 2; u < 72; ++u) {
    const double source = (u + 0.5) * 50 / 75 - 0.5;  // in old pixels
    EXPECT_NEAR(out.at<uint8_t>(0, u), 4 * source, 0.5 + 1e-9) << u;
  }
}

// Halving a one-pixel checkerboard gives mid-grey everywhere: every source
// pixel counts, where sampling would alias to black or white.
TEST(TentResize, ShrinkingAveragesInsteadOfAliasing) {
  cv::Mat board(40, 40, CV_8UC1);
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 40; ++x) board.at<uint8_t>(y, x) = (x + y) % 2 * 255;
  }
  const cv::Mat out = TentResize(board, cv::Size(20, 20));
  for (int y = 1; y < 19; ++y) {
    for (int x = 1; x < 19; ++x) {
      EXPECT_NEAR(out.at<uint8_t>(y, x), 127.5, 1) << x << "," << y;
    }
  }
}

}  // namespace
}  // namespace vantage
