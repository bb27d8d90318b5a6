// Incremental structure from motion. The order of the steps, as in COLMAP:
//
//   Initialize (strict thresholds, then relaxed step by step) -> AdjustGlobally
//   loop: NextImages -> RegisterImage -> TriangulateImage -> AdjustLocally
//         -> FilterLocal -> (grown enough?) AdjustGlobally -> FilterAll
//         -> Retriangulate -> checkpoint
//   when nothing registers: retry every unregistered image with relaxed PnP
//   thresholds, re-triangulate, and retry again while anything changes;
//   then a new model from the images left, as long as they hold a valid
//   initial pair. Finally models that share enough 3D points (through
//   common tracks) are aligned by a robust similarity, merged, re-adjusted
//   and grown again.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ba/bundle_adjustment.h"
#include "pipeline/model/mapper_input.h"
#include "pipeline/sfm/absolute_pose.h"
#include "pipeline/sfm/triangulation.h"

namespace vantage {

// PnP thresholds of the retry pass once a model stops growing: fewer
// inliers than the normal pass asks for, but a tighter threshold (a low
// reprojection error) and inliers spread over the image.
AbsolutePoseOptions RelaxedRegistrationOptions();

struct MapperOptions {
  TriangulationOptions triangulation;
  AbsolutePoseOptions registration;
  AbsolutePoseOptions relaxed_registration = RelaxedRegistrationOptions();
  // The relaxed pass also needs the inliers spread: the standard deviation
  // of their pixels along the narrowest direction at least this share of
  // the image's shorter side (a uniform spread gives 0.29). A clump below
  // a sixth of that pins the viewing direction but leaves the rotation
  // about it and the translation along it to a few noisy pixels; the
  // same share at any resolution.
  double relaxed_min_spread = 0.05;
  // Initial pair. The strict thresholds: verified inliers (a count) and
  // median triangulation angle (the baseline-to-depth ratio of the two-
  // view model, an angle of the geometry, so the same at any resolution:
  // below a degree or so the model's depths hinge on the focal length and
  // distortion, which are still priors).
  int init_min_inliers = 100;
  double init_min_angle_deg = 4.0;
  // When no pair meets them: up to `init_relaxations` more rounds, each
  // halving both (as COLMAP), not below the floors: verification's own
  // minimum count, and one degree.
  int init_relaxations = 3;
  int init_min_inliers_floor = 15;
  double init_min_angle_floor_deg = 1.0;
  int init_max_pairs_tried = 30;   // candidate pairs per round
  double init_max_error_px = 4.0;  // relative pose RANSAC threshold
  int init_min_points = 50;        // triangulated by the initial pair
  double filter_max_reprojection_px = 4.0;
  double filter_min_angle_deg = 1.5;
  int local_ba_images = 6;  // the new image and its best neighbours
  // Relative cost change at which a local adjustment stops (model_builder:
  // measured on 100 photos round an object, 1e-6 -> 1e-4 with the shared
  // camera held took mapping from 46.7 to about 24 s, the same model and
  // mean error to 0.0003 px: README "Mappers").
  double local_ba_function_tolerance = 1e-4;
  double global_ba_growth = 0.1;  // global BA after this relative growth
  int min_model_images = 3;  // smaller models are discarded (after merging)
  int max_models = 20;
  // Verified pairs flagged risky (PairRisk: uncertain pose, wide
  // viewpoint) count this much per flag when initial pairs and next images
  // are ranked; they are still used.
  double risky_pair_weight = 0.5;
  // Models are merged when a similarity maps at least this many of the 3D
  // points they share (the same track) within `merge_max_reprojection_px`
  // of their observations in both models: the same count verification
  // asks of a pair, in pixels like every reprojection gate.
  int merge_min_inliers = 15;
  double merge_max_reprojection_px = 4.0;
  // Intrinsics refined in bundle adjustment for cameras whose focal length
  // is not trusted; trusted ones are refined only with refine_known.
  IntrinsicsRefinement refine_unknown =
      IntrinsicsRefinement::kFocalAndDistortion;
  IntrinsicsRefinement refine_known = IntrinsicsRefinement::kNone;
  double loss_scale_px = 1.0;         // Huber scale in every BA
  int global_ba_max_iterations = 50;  // LM iterations of a whole-model BA
  // Relative cost change at which a whole-model BA other than the final
  // one stops (the final one: below): filtering
  // and re-triangulation change each earlier problem right after it, so
  // its last digits are wasted work. A ratio, the same at any resolution
  // (README "Mappers" has the iterations and times it saved).
  double intermediate_ba_function_tolerance = 1e-5;
  // The same for the final adjustment, the one with covariance. It starts
  // from a model already adjusted twice at 1e-5, so what is left is a slow
  // creep of ~1e-6 of the cost per iteration (about 0.1 px^2 in 10^5): a
  // step whose squared Mahalanobis length, 2 x change / sigma^2, is below
  // one, i.e. inside the poses' own uncertainty. 1e-5 stops after the
  // few iterations that still move a pose by more than that (README
  // "Mappers": iterations, time and pose errors at both settings).
  double final_ba_function_tolerance = 1e-5;
  // Threads of every BA: the native solver's sums are split the same way
  // on any thread count, so the model's bits do not depend on it.
  int ba_threads = 1;
  int seed = 0;
  std::string Check() const;
};

struct MapperModel {
  Reconstruction reconstruction;  // registered images, points, cameras
  std::vector<ImageId> registration_order;
  BundleAdjustmentSummary final_ba;  // with pose uncertainty
  // How the model started: the initial pair and the thresholds it met, or
  // the models it was merged from.
  std::string origin;
  int init_relaxation = 0;          // 0: the strict thresholds
  int relaxed_registrations = 0;    // images registered by the relaxed pass
  std::vector<std::string> merges;  // "merged model of N images: ..."
};

struct MapperResult {
  std::vector<MapperModel> models;              // largest first
  std::map<ImageId, std::string> unregistered;  // image -> why not
  size_t num_tracks = 0;
  size_t num_conflicting_matches = 0;  // TrackSet::num_conflicting_matches
  // --mapper clustered (clustered_mapper.h): each cluster's images, the
  // overlap included, and how many images were in more than one; empty
  // for the other mappers.
  std::vector<size_t> cluster_images;
  size_t cluster_overlap_images = 0;
  // Clusters whose result was found (MapperCallbacks::find_cluster_result)
  // rather than mapped in this call.
  size_t clusters_mapped_before = 0;
  // The global mapper handed the whole input to the incremental mapper
  // (why), or empty.
  std::string fallback_to_incremental;
};

struct MapperCallbacks {
  // After each registration: images registered in this model, images in
  // all, and the name of the image just registered.
  std::function<void(size_t registered, size_t total, const std::string&)>
      on_registered;
  // After each global BA, for checkpoints.
  std::function<void(const Reconstruction&, size_t model_index)> on_global_ba;
  // One line on what the mapper decided (initial pair, relaxations,
  // merges), for the log.
  std::function<void(const std::string&)> on_note;
  // --mapper clustered: a cluster's result mapped before (by its own job
  // on a cluster, or by a run that was killed), or nullopt to map it here;
  // and each cluster mapped here, to be kept. Called from worker threads.
  // Either may be empty.
  std::function<std::optional<MapperResult>(const std::vector<ImageId>&)>
      find_cluster_result;
  std::function<void(const std::vector<ImageId>&, const MapperResult&)>
      on_cluster_mapped;
};

MapperResult RunIncrementalMapper(const MapperInput& input,
                                  const MapperOptions& options,
                                  const MapperCallbacks& callbacks = {});

}  // namespace vantage
