// The view graph's edges for rotation averaging: one relative rotation per
// verified pair, from the pair's two-view geometry when verification
// estimated its pose, else estimated here from its inliers with the
// cameras' intrinsics priors (an essential matrix, as the initial pair).
// Chained pairs (kRiskChained, track closure) are no edges: their
// correspondences are the matched pairs' tracks, so their rotations would
// count the same observations a second time, and less accurately (wide
// baselines: 0.41 against 0.14 degrees median on bonsai); with them,
// rotation averaging and the loop check took 8x the pairs for the same
// model.
#pragma once

#include <vector>

#include "pipeline/global/rotation_averaging.h"
#include "pipeline/model/mapper_input.h"

namespace vantage {

struct ViewGraphEdges {
  std::vector<RelativeRotation> rotations;  // weight: the inlier count
  // Per edge, the mean focal length of its two cameras in pixels: turns a
  // gate in pixels at the image into the angle it means for this pair.
  std::vector<double> focal_px;
  size_t estimated_here = 0;    // pairs whose rotation this estimated
  size_t without_rotation = 0;  // verified pairs left out (no pose found)
  size_t chained_left_out = 0;  // chained pairs (kRiskChained), never edges
};

// `max_error_px`: the RANSAC threshold of the estimate, in pixels.
ViewGraphEdges RelativeRotationsOf(const MapperInput& input,
                                   double max_error_px, int threads,
                                   uint32_t seed);

// Sets the relative pose (R, t, has_relative_pose) of every verified pair
// that has none, as RelativeRotationsOf would estimate it; returns how many
// it set. For inputs made without verification (synthetic benchmarks), so
// that the mapper is timed on what the workspace would give it.
size_t EstimateMissingRelativePoses(MapperInput* input, double max_error_px,
                                    int threads, uint32_t seed);

}  // namespace vantage
