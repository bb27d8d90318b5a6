// Global structure from motion: all cameras placed at once, then refined,
// rather than one image at a time. The steps, as GLOMAP's:
//
//   relative rotations of the verified pairs (estimated here where
//   verification left none) -> triangle loops that do not close removed
//   -> connected components, largest first; for each:
//      rotation averaging (spanning tree, L1, Geman-McClure IRLS) -> pairs
//      disagreeing with the consensus removed, averaging again
//      -> global positioning of cameras and tracks from a random start ->
//      rounds of triangulating every track and adjusting, with gates wider
//      than the incremental mapper's, narrowing round by round -> every
//      track triangulated at its gates -> the incremental mapper's growth on
//      what is left (PnP for images the global steps could not place) and
//      its final refinement (adjust, filter, re-triangulate, adjust,
//      filter, adjust with covariance)
//      (a part the global steps cannot place goes to the incremental mapper)
//   -> models merged where they share points, as the incremental mapper.
// The same MapperResult, so the same outputs and report.
#pragma once

#include <set>

#include <string>
#include <vector>

#include "pipeline/global/global_positioning.h"
#include "pipeline/global/rotation_averaging.h"
#include "pipeline/sfm/incremental_mapper.h"

namespace vantage {

// Positioning as the mapper runs it. It starts from the spanning tree
// (the chain's shape, off in baseline lengths) and only starts the bundle
// adjustment, which then moves every camera to the reprojection optimum
// (the 8x round first takes cameras tens of pixels off): it stops when an
// iteration lowers the cost by less than 1e-3 of it. At 1e-4 the street
// of 3,000 images ran 30 iterations instead of 21 and bonsai (292) 34
// instead of 18 (1.9 -> 1.1 s), for the same models: bonsai 0.40484 px
// both, the streets of 300 (seeds 1-3), 1,000 and 3,000 within 0.01 deg
// of the same median rotation error (0.31 deg at 3,000 both). At 1e-6 the
// street of 3,000 ran 59, the last 30 lowering the cost by 0.2% in all.
// From a random start the solver's own 1e-6 stays: there the last
// iterations still unfold the chain (README "Mappers").
inline GlobalPositioningOptions MapperPositioningOptions() {
  GlobalPositioningOptions options;
  options.function_tolerance = 1e-3;
  return options;
}

struct GlobalMapperOptions {
  RotationAveragingOptions rotation;
  GlobalPositioningOptions positioning = MapperPositioningOptions();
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
  // Tracks for positioning: each image's longest this many (with at
  // least three placed views), all their rays, so that the problem grows
  // with the images, not with the features. A count of tracks, the same at
  // any resolution; large because positioning must pin the layout's shape
  // (a bend of the chain of cameras) well enough for the adjustment after
  // it, and a sample that small fails first where tracks are short.
  // Measurements: README "Mappers".
  int positioning_tracks_per_image = 400;
  // Weight of each verified pair's translation direction as a camera-to-
  // camera ray in positioning (0: points only, GLOMAP's default). Off
  // until each pair's direction is weighted by how well it is determined:
  // at one weight for all, wrong directions of short baselines bend the
  // layout as much as right ones straighten it (README "Mappers").
  double pair_direction_weight = 0;
  // An image with fewer positioning observations is left to PnP
  // registration afterwards (its centre would rest on too few rays).
  int min_positioning_observations = 12;
  // Gates (triangulation, filtering, Huber scale) of the refinement rounds
  // before the incremental mapper's own, as multiples of them (so in
  // pixels at the image, like them): the positioned cameras are a few to
  // tens of pixels off, so a round must let those observations in to pull
  // the poses right; one round at 8x (32 px) and 10 iterations brings
  // them within the normal gates as well as several longer rounds did
  // (README "Mappers").
  std::vector<double> refinement_gate_factors = {8};
  int refinement_max_iterations = 10;  // LM iterations per round
  // Relative cost change at which a round's adjustment stops before them.
  // A round only has to bring the poses inside the normal gates: every
  // track is triangulated and the whole model adjusted after it, the first
  // time to 1e-6 (below), so what a round leaves of a slow final creep is
  // taken up there, with every track instead of the round's subset. A
  // ratio, the same at any resolution. On bonsai (292 images) the round
  // stopped after 7 iterations instead of 10, with the same model (119.8k
  // points, 0.40484 px against 0.40487); on the synthetic streets of 300
  // (seeds 1-3) after 4-5, with median rotation errors of 0.035 / 0.037 /
  // 0.066 deg against 0.034 / 0.037 / 0.055.
  double refinement_function_tolerance = 1e-3;
  // Relative cost change at which the first whole-model adjustment after
  // the global steps stops (later ones stop at the incremental mapper's
  // 1e-5, MapperOptions). Positioned cameras carry errors of low spatial
  // frequency, a long chain bent as a whole, that a whole-model
  // adjustment removes by a small fraction of the cost per iteration; an
  // incremental model was adjusted at every step of its growth and has
  // none left. On the synthetic street of 300 (seeds 1-3) 1e-5 stopped at
  // 0.09-0.18 deg median rotation error, 1e-6 at 0.03-0.07 deg, the
  // incremental mapper's 0.03-0.06; on bonsai (292) the same model, 3%
  // more mapping time.
  double whole_model_ba_function_tolerance = 1e-6;
  int threads = 1;  // relative rotations estimated here (same result)
  // --mapper clustered (clustered_mapper.h): images per cluster before
  // the overlap, and the overlap (view_graph_partition.h).
  int cluster_images = 1000;
  double cluster_overlap = 0.25;
  std::string Check() const;
};

// The part of `input` on the given images: their cameras, images and the
// pairs between them.
MapperInput RestrictedTo(const MapperInput& input,
                         const std::set<ImageId>& images);

MapperResult RunGlobalMapper(const MapperInput& input,
                             const MapperOptions& options,
                             const GlobalMapperOptions& global,
                             const MapperCallbacks& callbacks = {});

}  // namespace vantage
