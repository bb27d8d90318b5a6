#include "pipeline/sfm/incremental_mapper.h"

#include <algorithm>
#include <cstdio>

#include "pipeline/sfm/model_builder.h"
#include "pipeline/sfm/model_growth.h"

namespace vantage {

AbsolutePoseOptions RelaxedRegistrationOptions() {
  AbsolutePoseOptions o;
  // Half the RANSAC threshold of the normal pass (pixels): the fewer the
  // inliers, the tighter they must fit.
  o.max_error_px = 4.0;
  // Verification's own minimum count: fewer correspondences than a pair
  // needs to be believed do not place a camera either.
  o.min_inliers = 15;
  o.min_inlier_ratio = 0.25;
  return o;
}

std::string MapperOptions::Check() const {
  if (!(local_ba_function_tolerance > 0 && local_ba_function_tolerance < 1)) {
    return "mapper: local BA function tolerance must be in (0, 1)";
  }
  if (std::string why = triangulation.Check(); !why.empty()) return why;
  if (std::string why = registration.Check(); !why.empty()) return why;
  if (std::string why = relaxed_registration.Check(); !why.empty()) {
    return "relaxed " + why;
  }
  if (!(relaxed_min_spread >= 0 && relaxed_min_spread < 1)) {
    return "mapper: relaxed min spread must be in [0, 1)";
  }
  if (init_min_inliers < 8) return "mapper: init min inliers must be >= 8";
  if (!(init_min_angle_deg > 0)) return "mapper: init min angle must be > 0";
  if (init_relaxations < 0) return "mapper: init relaxations must be >= 0";
  if (init_min_inliers_floor < 8) {
    return "mapper: init min inliers floor must be >= 8";
  }
  if (!(init_min_angle_floor_deg > 0)) {
    return "mapper: init min angle floor must be > 0";
  }
  if (!(filter_max_reprojection_px > 0)) {
    return "mapper: filter max reprojection error must be positive";
  }
  if (local_ba_images < 1) return "mapper: local BA needs at least 1 image";
  if (!(global_ba_growth >= 0)) return "mapper: global BA growth must be >= 0";
  if (min_model_images < 2) return "mapper: min model images must be >= 2";
  if (!(risky_pair_weight > 0 && risky_pair_weight <= 1)) {
    return "mapper: risky pair weight must be in (0, 1]";
  }
  if (merge_min_inliers < 3) return "mapper: merge min inliers must be >= 3";
  if (!(merge_max_reprojection_px > 0)) {
    return "mapper: merge max reprojection error must be positive";
  }
  if (ba_threads < 1) return "mapper: BA threads must be >= 1";
  if (!(intermediate_ba_function_tolerance > 0)) {
    return "mapper: intermediate BA function tolerance must be > 0";
  }
  if (!(final_ba_function_tolerance > 0)) {
    return "mapper: final BA function tolerance must be > 0";
  }
  if (global_ba_max_iterations < 1) {
    return "mapper: global BA iterations must be >= 1";
  }
  return "";
}

namespace {

// Initialises `builder` at the first level some pair meets.
bool InitializeRelaxing(internal::ModelBuilder& builder,
                        const MapperOptions& options, size_t model_index,
                        const MapperCallbacks& callbacks, MapperModel* model,
                        std::string* why_not) {
  const std::vector<internal::InitialPairLevel> levels =
      internal::InitialPairLevels(options);
  for (size_t k = 0; k < levels.size(); ++k) {
    const internal::InitialPairLevel& level = levels[k];
    std::string how;
    if (!builder.Initialize(level, why_not, &how)) continue;
    char text[512];
    std::snprintf(
        text, sizeof text,
        "model %zu started from %s, at thresholds >= %d inliers, "
        ">= %.1f deg%s%s",
        model_index, how.c_str(), level.min_inliers, level.min_angle_deg,
        level.allow_risky ? ", risky pairs allowed" : "",
        k == 0 ? " (strict)" : (", relaxation " + std::to_string(k)).c_str());
    model->origin = text;
    model->init_relaxation = static_cast<int>(k);
    internal::Note(callbacks, "mapper: " + model->origin);
    return true;
  }
  return false;
}

}  // namespace

MapperResult RunIncrementalMapper(const MapperInput& input,
                                  const MapperOptions& options,
                                  const MapperCallbacks& callbacks) {
  MapperResult result;
  const TrackSet tracks = BuildTracks(input);
  result.num_tracks = tracks.tracks.size();
  result.num_conflicting_matches = tracks.num_conflicting_matches;

  std::set<ImageId> remaining;
  for (const MapperImage& image : input.images)
    remaining.insert(image.image_id);
  std::map<ImageId, std::string> failures;
  std::string init_failure;
  // Intrinsics refined by the models so far: a later model of the same
  // camera starts from them rather than from the prior.
  std::map<CameraId, Camera> cameras = input.cameras;
  std::vector<MapperModel> models;
  while (static_cast<int>(models.size()) < options.max_models &&
         remaining.size() >= 2) {
    internal::ModelBuilder builder(input, tracks, remaining, options, &cameras);
    MapperModel started;
    if (!InitializeRelaxing(builder, options, models.size(), callbacks,
                            &started, &init_failure)) {
      break;
    }
    MapperModel model =
        internal::GrowModel(builder, options, callbacks, models.size(),
                            input.images.size(), &failures);
    model.origin = started.origin;
    model.init_relaxation = started.init_relaxation;
    for (ImageId id : model.registration_order) remaining.erase(id);
    if (static_cast<int>(model.registration_order.size()) >=
        options.min_model_images) {
      for (const auto& [id, camera] : model.reconstruction.cameras()) {
        bool used = false;
        for (const auto& [iid, image] : model.reconstruction.images()) {
          used = used || image.camera_id == id;
        }
        if (used) cameras[id] = camera;
      }
    }
    models.push_back(std::move(model));
  }
  internal::MergeModels(input, tracks, options, callbacks, &models, &failures);
  internal::FinishMapperResult(input, options, std::move(models),
                               std::move(failures), init_failure, &result);
  return result;
}

}  // namespace vantage
