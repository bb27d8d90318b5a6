// Undistorted images against the truth: a smooth pattern painted on the
// normalised image plane, photographed through a distorting camera, must
// come out of UndistortImage as the same pattern seen through the PINHOLE
// camera; and shifted images against exact sums: the interpolation is
// COLMAP's, in double precision, with its rounding and its border rule.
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

// A PINHOLE camera with a power-of-two focal length, and the same camera
// moved by (dx, dy) px: warping between them reads the source at exactly
// x + dx, y + dy (every step of the ray and its projection is exact).
struct ShiftedPair {
  Camera camera, shifted;
};

ShiftedPair Shift(double dx, double dy) {
  const Camera camera{1, CameraModelId::kPinhole, 64, 48, {512, 512, 32, 24}};
  Camera shifted = camera;
  shifted.params = {512, 512, 32 - dx, 24 - dy};
  return {camera, shifted};
}

cv::Mat RandomImage(const Camera& camera) {
  cv::Mat image(camera.height, camera.width, CV_8UC3);
  cv::RNG rng(15);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  return image;
}

// 33/128 px is no multiple of 1/32 px, cv::remap's grid for sample
// positions (it would read at 1/4 and be off by up to 2 grey levels). The
// weights (95/128, 33/128 along x; 11/16, 5/16 along y) and every sum are
// exact in double, so each value must be the exact sum rounded, half up.
TEST(UndistortImage, InterpolatesInDoublePrecision) {
  const ShiftedPair p = Shift(33.0 / 128, 5.0 / 16);
  const cv::Mat image = RandomImage(p.camera);
  const cv::Mat out = UndistortImage(image, p.camera, p.shifted);
  ASSERT_EQ(out.size(), image.size());
  int wrong = 0;
  for (int y = 0; y + 1 < image.rows; ++y) {
    for (int x = 0; x + 1 < image.cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        auto v = [&](int r, int q) { return image.at<cv::Vec3b>(r, q)[c]; };
        // 2048 times the interpolated value.
        const int sum = 11 * (95 * v(y, x) + 33 * v(y, x + 1)) +
                        5 * (95 * v(y + 1, x) + 33 * v(y + 1, x + 1));
        wrong += out.at<cv::Vec3b>(y, x)[c] != (sum + 1024) / 2048;
      }
    }
  }
  EXPECT_EQ(wrong, 0);
}

// Half a pixel along x: every value is the mean of two neighbours, and
// half of them end in .5, which COLMAP rounds up (away from zero, not to
// even). Its border rule, from its bottom-up bitmaps, holds a sample at
// y = 0 to have no source but one at y = height - 1 to have one; and at
// x = width - 1 none.
TEST(UndistortImage, RoundsHalvesUpAndKeepsColmapsBorder) {
  const ShiftedPair p = Shift(0.5, 0);
  const cv::Mat image = RandomImage(p.camera);
  const cv::Mat out = UndistortImage(image, p.camera, p.shifted);
  int wrong = 0, ties = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b got = out.at<cv::Vec3b>(y, x);
      if (y == 0 || x == image.cols - 1) {
        wrong += got != cv::Vec3b(0, 0, 0);
        continue;
      }
      for (int c = 0; c < 3; ++c) {
        const int a = image.at<cv::Vec3b>(y, x)[c];
        const int b = image.at<cv::Vec3b>(y, x + 1)[c];
        ties += (a + b) % 2;
        wrong += got[c] != (a + b + 1) / 2;
      }
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(ties, 1000);  // the rule was exercised
}

}  // namespace
}  // namespace vantage
