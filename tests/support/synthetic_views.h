// Synthetic views with known overlaps for retrieval tests: unrelated
// scenes, each a ring of images over a ring of surface points, every point
// with its own RootSIFT-like descriptor seen, with noise, by the images
// whose window covers it, plus clutter descriptors seen once. An image's
// true neighbours are the images that share most points with it.
#pragma once

#include <cstdint>
#include <vector>

#include "pipeline/model/feature_types.h"

namespace vantage::testing {

struct RingWorldOptions {
  int scenes = 3;
  int images_per_scene = 10;
  int points_per_scene = 2000;
  // Each image sees a window of 30% of its ring, moved by 10% per image:
  // images d apart share 30 - 10 d % of the ring (none beyond 2).
  double window = 0.3;
  uint32_t seed = 7;
};

// Image s * images_per_scene + i is image i of scene s.
std::vector<Descriptors> MakeRingWorld(const RingWorldOptions& options);

// Ring distance of two images of one scene; -1 for different scenes.
int RingDistance(const RingWorldOptions& options, int a, int b);

}  // namespace vantage::testing
