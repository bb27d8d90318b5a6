// Global structure from motion: all cameras placed at once, then refined,
// rather than one image at a time. The steps, as GLOMAP's:
//
//   relative rotations of the verified pairs (estimated here where
//   verification left none) -> triangle loops that do not close removed
//   -> connected components, largest first; for each:
//      rotation averaging (spanning tree, L1, Geman-McClure IRLS) -> pairs
//      disagreeing with the consensus removed, averaging again
//      -> global positioning of cameras and a sample of tracks from a
//      random start -> the poses adjusted with every track, first with
//      gates wider than the incremental mapper's, then with its own
//      (re-triangulating and filtering between rounds)
//      -> the incremental mapper's growth on what is left (PnP for images
//      the global steps could not place) and its final refinement
//   -> models merged where they share points, as the incremental mapper.
// The same MapperResult, so the same outputs and report.
#pragma once

#include <string>
#include <vector>

#include "pipeline/global/global_positioning.h"
#include "pipeline/global/rotation_averaging.h"
#include "pipeline/sfm/incremental_mapper.h"

namespace vantage {

struct GlobalMapperOptions {
  RotationAveragingOptions rotation;
  GlobalPositioningOptions positioning;
  // Triangle loops that may not close by more than this, in pixels at the
  // image (the angle times the pairs' focal length, so the same gate at any
  // resolution and lens): three relative rotations, each trusted to the
  // 4 px verification asks of a pair's rotation, compose to about 7 px
  // (sqrt 3 x 4); 20 px is three of those standard deviations.
  double max_cycle_error_px = 20;
  // After averaging, a pair whose rotation disagrees with the estimate by
  // more than this (pixels at its focal length) is dropped and the
  // rotations averaged again: the same reasoning as the loop gate, for one
  // pair instead of three, and the Geman-McClure scale has already taken
  // such pairs' pull away.
  double max_rotation_residual_px = 12;
  // Tracks for positioning, longest first, until each image has this many
  // observations among them: the problem grows with the images, not with
  // the features, and a few hundred rays fix a camera's centre far better
  // than the bundle adjustment after it needs.
  int positioning_observations_per_image = 250;
  // An image with fewer positioning observations is left to PnP
  // registration afterwards (its centre would rest on too few rays).
  int min_positioning_observations = 12;
  // Gates (triangulation, filtering, Huber scale) of the refinement rounds
  // before the incremental mapper's own, as multiples of them: the global
  // estimate is a few pixels to tens of pixels off, so the first round must
  // let those observations in to pull the poses right.
  std::vector<double> refinement_gate_factors = {16, 4};
  int refinement_max_iterations = 20;  // LM iterations per loose round
  int threads = 1;  // relative rotations estimated here (same result)
  std::string Check() const;
};

MapperResult RunGlobalMapper(const MapperInput& input,
                             const MapperOptions& options,
                             const GlobalMapperOptions& global,
                             const MapperCallbacks& callbacks = {});

}  // namespace vantage
