// Incremental structure from motion. The order of the steps, as in COLMAP:
//
//   FindInitialPair -> InitializeFromPair -> AdjustGlobally
//   loop: NextImages -> RegisterImage -> TriangulateImage -> AdjustLocally
//         -> FilterLocal -> (grown enough?) AdjustGlobally -> FilterAll
//         -> Retriangulate -> checkpoint
//   until no image can be registered; then a new model from the images
//   left, as long as they hold a valid initial pair.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "ba/bundle_adjustment.h"
#include "pipeline/absolute_pose.h"
#include "pipeline/mapper_input.h"
#include "pipeline/triangulation.h"

namespace vantage {

struct MapperOptions {
  TriangulationOptions triangulation;
  AbsolutePoseOptions registration;
  int init_min_inliers = 100;       // initial pair: verified inliers
  double init_min_angle_deg = 4.0;  // initial pair: median ray angle
  int init_max_pairs_tried = 30;
  double init_max_error_px = 4.0;  // relative pose RANSAC threshold
  int init_min_points = 50;        // triangulated by the initial pair
  double filter_max_reprojection_px = 4.0;
  double filter_min_angle_deg = 1.5;
  int local_ba_images = 6;        // the new image and its best neighbours
  double global_ba_growth = 0.1;  // global BA after this relative growth
  int max_registration_attempts = 3;
  int min_model_images = 3;  // smaller models are discarded
  int max_models = 20;
  // Intrinsics refined in bundle adjustment for cameras whose focal length
  // is not trusted; trusted ones are refined only with refine_known.
  IntrinsicsRefinement refine_unknown =
      IntrinsicsRefinement::kFocalAndDistortion;
  IntrinsicsRefinement refine_known = IntrinsicsRefinement::kNone;
  double loss_scale_px = 1.0;  // Huber scale in every BA
  int ba_threads = 1;          // 1 keeps BA, and so the model, bit-reproducible
  int seed = 0;
  std::string Check() const;
};

struct MapperModel {
  Reconstruction reconstruction;  // registered images, points, cameras
  std::vector<ImageId> registration_order;
  BundleAdjustmentSummary final_ba;  // with pose uncertainty
};

struct MapperResult {
  std::vector<MapperModel> models;              // largest first
  std::map<ImageId, std::string> unregistered;  // image -> why not
  size_t num_tracks = 0;
  size_t num_split_tracks = 0;
};

struct MapperCallbacks {
  // After each registration: images registered in this model, images in
  // all, and the name of the image just registered.
  std::function<void(size_t registered, size_t total, const std::string&)>
      on_registered;
  // After each global BA, for checkpoints.
  std::function<void(const Reconstruction&, size_t model_index)> on_global_ba;
};

MapperResult RunIncrementalMapper(const MapperInput& input,
                                  const MapperOptions& options,
                                  const MapperCallbacks& callbacks = {});

}  // namespace vantage
