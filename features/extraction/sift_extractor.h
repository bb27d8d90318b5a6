// SIFT keypoints and RootSIFT descriptors through OpenCV's cv::SIFT.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "pipeline/model/feature_types.h"

namespace vantage {

struct SiftOptions {
  // Keypoint locations kept, strongest (by DoG response) first. As in
  // COLMAP, the cap counts locations, not descriptors: a location whose
  // gradient histogram has several peaks keeps up to max_orientations of
  // them, each with its own descriptor (so up to twice as many features).
  int max_features = 8192;
  int max_orientations = 2;   // descriptors per location (COLMAP's default)
  int max_image_size = 3200;  // longest side used for extraction, px;
                              // keypoints are mapped back to full size
  bool root_sift = true;      // L1-normalise and square-root
  int octave_layers = 3;      // cv::SIFT nOctaveLayers
  // cv::SIFT contrastThreshold. OpenCV divides it by octave_layers inside,
  // so this default is lower than OpenCV's 0.04 to approach COLMAP's
  // detection density: 0.02 / 3 is COLMAP's DoG peak_threshold, and on a
  // fountain image it detects ~15.6k and keeps 8192, as COLMAP does.
  double contrast_threshold = 0.02;
  double edge_threshold = 10;  // cv::SIFT edgeThreshold
  double sigma = 1.6;          // cv::SIFT sigma

  std::string Check() const;  // empty if valid, else what is wrong
};

// `image` is 8-bit BGR or grey at full resolution; keypoint colours are
// sampled from it. `keep`, if not empty, is an 8-bit mask of the image's
// size (io/images/image_mask.h): no keypoint lies on a zero pixel of it
// (the pixel that holds the keypoint's full-resolution position), and the
// cap counts only the keypoints kept. Deterministic.
// The RGB of the pixel under a keypoint at x, y (pixel centres at +0.5,
// COLMAP's convention) of a grey or BGR image, clamped to the image: the
// colour a keypoint is stored with.
std::array<uint8_t, 3> ColourAt(const cv::Mat& image, float x, float y);

ImageFeatures ExtractSift(const cv::Mat& image, const SiftOptions& options,
                          const cv::Mat& keep = cv::Mat());

}  // namespace vantage
