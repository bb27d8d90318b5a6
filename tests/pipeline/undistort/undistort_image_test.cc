// Undistorted images against the truth: a smooth pattern painted on the
// normalised image plane, photographed through a distorting camera, must
// come out of UndistortImage as the same pattern seen through the PINHOLE
// camera.
#include "pipeline/undistort/undistort_image.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pipeline/undistort/undistorted_camera.h"

namespace vantage {
namespace {

// Grey levels of the pattern at normalised coordinates (u, v): slow enough
// that bilinear interpolation of it is exact to a fraction of a level.
cv::Vec3b Pattern(double u, double v) {
  const double a = 128 + 90 * std::sin(9 * u) * std::cos(7 * v);
  const double b = 128 + 90 * std::cos(5 * u + 3 * v);
  return cv::Vec3b(cv::saturate_cast<uint8_t>(a), cv::saturate_cast<uint8_t>(b),
                   cv::saturate_cast<uint8_t>(0.5 * (a + b)));
}

// The photo `camera` takes of the pattern.
cv::Mat Photograph(const Camera& camera) {
  cv::Mat image(camera.height, camera.width, CV_8UC3);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector2d uv = PixelToNormalized(
          camera.model, camera.params.data(), {x + 0.5, y + 0.5});
      image.at<cv::Vec3b>(y, x) = Pattern(uv.x(), uv.y());
    }
  }
  return image;
}

Camera BarrelCamera() {
  Camera c;
  c.camera_id = 1;
  c.model = CameraModelId::kRadial;
  c.width = 400;
  c.height = 300;
  c.params = {360, 203.5, 148.25, -0.15, 0.03};
  return c;
}

// Largest and mean difference over the pixels at least `border` px inside
// the picture and from any black pixel of `out` (pixels without a source:
// the resize blends their black into their neighbours).
void Compare(const cv::Mat& out, const cv::Mat& truth, int border,
             double* worst, double* mean, double* blank_share) {
  cv::Mat black;
  cv::inRange(out, cv::Scalar::all(0), cv::Scalar::all(0), black);
  cv::Mat near_black;
  cv::dilate(black, near_black,
             cv::Mat::ones(2 * border + 1, 2 * border + 1, CV_8UC1));
  double sum = 0;
  int n = 0, blank = 0;
  *worst = 0;
  for (int y = border; y < out.rows - border; ++y) {
    for (int x = border; x < out.cols - border; ++x) {
      const cv::Vec3b a = out.at<cv::Vec3b>(y, x);
      blank += black.at<uint8_t>(y, x) != 0;
      if (near_black.at<uint8_t>(y, x)) continue;
      const cv::Vec3b b = truth.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) {
        const double d = std::abs(a[c] - b[c]);
        *worst = std::max(*worst, d);
        sum += d;
        ++n;
      }
    }
  }
  *mean = n ? sum / n : 0;
  *blank_share = static_cast<double>(blank) /
                 ((out.rows - 2 * border) * (out.cols - 2 * border));
}

TEST(UndistortImage, GivesThePinholeViewOfTheScene) {
  const Camera camera = BarrelCamera();
  const cv::Mat photo = Photograph(camera);
  for (double blank_pixels : {0.0, 1.0}) {
    SCOPED_TRACE(blank_pixels);
    UndistortOptions options;
    options.blank_pixels = blank_pixels;
    const Camera pinhole = UndistortedCamera(camera, options);
    const cv::Mat out = UndistortImage(photo, camera, pinhole);
    ASSERT_EQ(out.cols, pinhole.width);
    ASSERT_EQ(out.rows, pinhole.height);
    double worst, mean, blank;
    Compare(out, Photograph(pinhole), 2, &worst, &mean, &blank);
    std::cout << "blank_pixels " << blank_pixels << ": " << pinhole.width
              << " x " << pinhole.height << ", mean error " << mean << ", max "
              << worst << " grey levels, " << 100 * blank
              << " % without a source\n";
    // Two interpolations (warp, then resize) of a smooth pattern and its
    // rounding to bytes in both pictures; measured 0.23 mean, 2 max.
    EXPECT_LT(mean, 0.5);
    EXPECT_LE(worst, 3);
    if (blank_pixels == 0) {
      EXPECT_EQ(blank, 0);  // the crop has a source everywhere
    } else {
      EXPECT_GT(blank, 0.01);  // barrel distortion leaves corners empty
    }
  }
}

TEST(UndistortImage, KeepsGreyImagesGreyAndHonoursTheSizeLimit) {
  const Camera camera = BarrelCamera();
  cv::Mat grey;
  cv::cvtColor(Photograph(camera), grey, cv::COLOR_BGR2GRAY);
  UndistortOptions options;
  options.max_image_size = 200;
  const Camera pinhole = UndistortedCamera(camera, options);
  EXPECT_EQ(std::max(pinhole.width, pinhole.height), 200);
  const cv::Mat out = UndistortImage(grey, camera, pinhole);
  EXPECT_EQ(out.type(), CV_8UC1);
  EXPECT_EQ(out.cols, pinhole.width);
  EXPECT_EQ(out.rows, pinhole.height);
}

}  // namespace
}  // namespace vantage
