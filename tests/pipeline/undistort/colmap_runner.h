// COLMAP 3.8 as the reference undistorter in the tests, when installed:
// running its image_undistorter and comparing images with ours.
#pragma once

#include <filesystem>
#include <string>

#include "pipeline/model/reconstruction.h"

namespace vantage::testing {

bool ColmapInstalled();

// `colmap image_undistorter --output_type COLMAP OPTIONS` of the model in
// `model` (text or binary) and the photos in `images` into `out`, then its
// model converted to text into out/txt. False (and a test failure) when
// either command fails.
bool RunColmapUndistorter(const std::filesystem::path& images,
                          const std::filesystem::path& model,
                          const std::filesystem::path& out,
                          const std::string& options);

// Every camera of `ours` is in `colmap` with the same size and parameters
// (to 1e-12, relative).
void ExpectSameCameras(const Reconstruction& ours,
                       const Reconstruction& colmap);

struct ImageDifference {
  size_t compared = 0;  // channel values where neither image is black
  double mean = 0;      // mean |difference|, grey levels
  int max = 0;
  double share_differing = 0;  // of the compared values
  double share_above_1 = 0;
};

// Two images of the same size, compared where both have a source (not
// black: undistortion leaves pixels without a source black); a test
// failure when they cannot be read or differ in size.
ImageDifference CompareImages(const std::filesystem::path& a,
                              const std::filesystem::path& b);

}  // namespace vantage::testing
