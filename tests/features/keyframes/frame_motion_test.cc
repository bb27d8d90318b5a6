// Per-frame measurements (features/keyframes/frame_motion.h) on frames with
// known motion: a texture shifted by a known number of pixels, at two
// resolutions; a cut; a blurred frame.
#include "features/keyframes/frame_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "tests/support/synthetic_video.h"

namespace vantage {
namespace {

using testing::MakeTexture;

// A width x height window of `texture` at (x, 0).
cv::Mat Window(const cv::Mat& texture, int x, int width, int height) {
  return texture(cv::Rect(x, 0, width, height)).clone();
}

TEST(FrameMotion, MeasuresAShiftAsAFractionOfTheDiagonalAtAnyResolution) {
  for (const int scale : {1, 2}) {
    // 640x480 tracked as it is; 1280x960 shrunk to 640x480 first.
    const int width = 640 * scale, height = 480 * scale;
    cv::Mat texture = MakeTexture(800, 600, 5);
    cv::resize(texture, texture, cv::Size(), scale, scale, cv::INTER_LINEAR);
    FrameMotionMeter meter;
    const FrameMeasurement first =
        meter.Measure(Window(texture, 0, width, height));
    EXPECT_EQ(first.step_parallax, 0);
    EXPECT_EQ(first.tracked_fraction, 1);
    EXPECT_GT(first.tracked, 200);
    // 8 px of 640x480 (diagonal 800): 1% of the diagonal.
    const FrameMeasurement moved =
        meter.Measure(Window(texture, 8 * scale, width, height));
    std::cout << width << "x" << height << ": step " << moved.step_parallax
              << ", tracked " << moved.tracked << " (" << moved.tracked_fraction
              << ")\n";
    EXPECT_NEAR(moved.step_parallax, 0.01, 0.0005);
    EXPECT_GT(moved.tracked_fraction, 0.8);
  }
}

TEST(FrameMotion, ACutLosesTheTracks) {
  FrameMotionMeter meter;
  meter.Measure(MakeTexture(640, 480, 1));
  const FrameMeasurement cut = meter.Measure(MakeTexture(640, 480, 2));
  std::cout << "cut: tracked " << cut.tracked << " (" << cut.tracked_fraction
            << ")\n";
  EXPECT_LT(cut.tracked_fraction, 0.3);
}

TEST(FrameMotion, BlurLowersTheSharpness) {
  const cv::Mat sharp = MakeTexture(640, 480, 3);
  cv::Mat blurred;
  cv::GaussianBlur(sharp, blurred, cv::Size(0, 0), 2.0);
  FrameMotionMeter meter;
  const double s = meter.Measure(sharp).sharpness;
  const double b = meter.Measure(blurred).sharpness;
  std::cout << "sharpness: sharp " << s << ", blurred " << b << "\n";
  EXPECT_LT(b, 0.3 * s);
}

TEST(FrameMotion, ABlankFrameCollapsesTracking) {
  FrameMotionMeter meter;
  meter.Measure(cv::Mat(480, 640, CV_8UC3, cv::Scalar(100, 100, 100)));
  const FrameMeasurement after = meter.Measure(MakeTexture(640, 480, 4));
  EXPECT_EQ(after.tracked, 0);
  EXPECT_EQ(after.tracked_fraction, 0);
}

}  // namespace
}  // namespace vantage
