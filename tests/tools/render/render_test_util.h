// Scenes and picture measurements shared by the render tests.
#pragma once

#include <opencv2/core.hpp>
#include <random>

#include "datasets/synthetic_scene.h"
#include "io/ply/ply_io.h"

namespace vantage::testing {

// Cameras along a path looking at coloured points, with image sizes (so
// that frusta can be drawn).
inline Reconstruction PinholeScene(int cameras = 12, int points = 6000) {
  SyntheticSceneOptions options;
  options.num_cameras = cameras;
  options.num_points = points;
  options.model = CameraModelId::kPinhole;
  options.seed = 7;
  Reconstruction r = SynthesizeScene(options).truth;
  std::mt19937 rng(3);
  for (auto& [id, point] : r.mutable_points()) {
    // Bright enough that depth shading never makes a point look red.
    point.color = {static_cast<uint8_t>(100 + rng() % 150),
                   static_cast<uint8_t>(100 + rng() % 150),
                   static_cast<uint8_t>(100 + rng() % 150)};
  }
  return r;
}

// Share of pixels of `picture` (BGR) further than `tolerance` from
// `background` in any channel.
inline double ShareNotBackground(const cv::Mat& picture,
                                 const cv::Vec3b& background,
                                 int tolerance = 12) {
  size_t count = 0;
  for (int y = 0; y < picture.rows; ++y) {
    for (int x = 0; x < picture.cols; ++x) {
      const cv::Vec3b p = picture.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) {
        if (std::abs(p[c] - background[c]) > tolerance) {
          ++count;
          break;
        }
      }
    }
  }
  return static_cast<double>(count) / (picture.rows * picture.cols);
}

inline bool IsRed(const cv::Vec3b& bgr) {
  return bgr[2] > 180 && bgr[1] < 60 && bgr[0] < 60;
}

}  // namespace vantage::testing
