#include "pipeline/incremental_mapper.h"

#include <algorithm>

#include "pipeline/model_builder.h"

namespace vantage {

std::string MapperOptions::Check() const {
  if (std::string why = triangulation.Check(); !why.empty()) return why;
  if (std::string why = registration.Check(); !why.empty()) return why;
  if (init_min_inliers < 8) return "mapper: init min inliers must be >= 8";
  if (!(init_min_angle_deg > 0)) return "mapper: init min angle must be > 0";
  if (!(filter_max_reprojection_px > 0)) {
    return "mapper: filter max reprojection error must be positive";
  }
  if (local_ba_images < 1) return "mapper: local BA needs at least 1 image";
  if (!(global_ba_growth >= 0)) return "mapper: global BA growth must be >= 0";
  if (min_model_images < 2) return "mapper: min model images must be >= 2";
  if (ba_threads < 1) return "mapper: BA threads must be >= 1";
  return "";
}

namespace {

// Mean reprojection error of each point, stored in Point3D::error.
void ComputePointErrors(Reconstruction* rec) {
  for (auto& [id, point] : rec->mutable_points()) {
    double sum = 0;
    int n = 0;
    for (const TrackElement& el : point.track) {
      const Image& image = rec->image(el.image_id);
      if (auto r = rec->Residual(image, image.observations[el.point2d_idx])) {
        sum += r->norm();
        ++n;
      }
    }
    point.error = n ? sum / n : -1;
  }
}

// Grows one model from `images` until no image can be added.
MapperModel GrowModel(internal::ModelBuilder& builder,
                      const MapperOptions& options,
                      const MapperCallbacks& callbacks, size_t model_index,
                      size_t total_images,
                      std::map<ImageId, std::string>* failures) {
  auto report = [&](ImageId id) {
    if (callbacks.on_registered) {
      callbacks.on_registered(builder.num_registered(), total_images,
                              builder.reconstruction().image(id).name);
    }
  };
  for (ImageId id : builder.order()) report(id);
  std::map<ImageId, int> attempts;
  size_t last_global = builder.num_registered();
  while (true) {
    bool registered = false;
    for (ImageId id : builder.NextImages()) {
      if (attempts[id] >= options.max_registration_attempts) continue;
      std::string why;
      if (!builder.RegisterImage(id, &why)) {
        ++attempts[id];
        (*failures)[id] = why;
        continue;
      }
      failures->erase(id);
      builder.TriangulateImage(id);
      builder.AdjustLocally(id);
      report(id);
      registered = true;
      if (builder.num_registered() >=
          last_global * (1.0 + options.global_ba_growth) + 1) {
        builder.AdjustGlobally(false);
        builder.FilterPoints(
            std::set<ImageId>(builder.order().begin(), builder.order().end()));
        builder.Retriangulate();
        last_global = builder.num_registered();
        if (callbacks.on_global_ba) {
          callbacks.on_global_ba(builder.reconstruction(), model_index);
        }
      }
      break;  // re-rank: the model changed
    }
    if (!registered) break;
  }
  // Final refinement: adjust, clean, fill in, adjust with covariance.
  const std::set<ImageId> all(builder.order().begin(), builder.order().end());
  builder.AdjustGlobally(false);
  builder.FilterPoints(all);
  builder.Retriangulate();
  builder.AdjustGlobally(false);
  builder.FilterPoints(all);
  builder.AdjustGlobally(true);
  // Images never tried had too few 2D-3D correspondences: say how few.
  for (const auto& [id, image] : builder.reconstruction().images()) {
    if (image.registered || failures->count(id)) continue;
    const size_t seen = builder.VisiblePoints(id).size();
    if (seen == 0) continue;  // not connected: said later
    (*failures)[id] = "sees only " + std::to_string(seen) +
                      " points of model " + std::to_string(model_index) +
                      " (registration needs " +
                      std::to_string(options.registration.min_inliers) + ")";
  }

  MapperModel model;
  model.registration_order = builder.order();
  model.final_ba = builder.last_global_ba();
  model.reconstruction = std::move(builder.mutable_reconstruction());
  // Keep only registered images in the exported model.
  auto& images = model.reconstruction.mutable_images();
  for (auto it = images.begin(); it != images.end();) {
    it = it->second.registered ? std::next(it) : images.erase(it);
  }
  ComputePointErrors(&model.reconstruction);
  if (callbacks.on_global_ba) {
    callbacks.on_global_ba(model.reconstruction, model_index);
  }
  return model;
}

}  // namespace

MapperResult RunIncrementalMapper(const MapperInput& input,
                                  const MapperOptions& options,
                                  const MapperCallbacks& callbacks) {
  MapperResult result;
  const TrackSet tracks = BuildTracks(input);
  result.num_tracks = tracks.tracks.size();
  result.num_split_tracks = tracks.num_inconsistent_split;

  std::set<ImageId> remaining;
  for (const MapperImage& image : input.images)
    remaining.insert(image.image_id);
  std::map<ImageId, std::string> failures;
  std::string init_failure;
  while (static_cast<int>(result.models.size()) < options.max_models &&
         remaining.size() >= 2) {
    internal::ModelBuilder builder(input, tracks, remaining, options);
    if (!builder.Initialize(&init_failure)) break;
    MapperModel model =
        GrowModel(builder, options, callbacks, result.models.size(),
                  input.images.size(), &failures);
    for (ImageId id : model.registration_order) remaining.erase(id);
    if (static_cast<int>(model.registration_order.size()) <
        options.min_model_images) {
      for (ImageId id : model.registration_order) {
        failures[id] = "only in a model of " +
                       std::to_string(model.registration_order.size()) +
                       " images (minimum " +
                       std::to_string(options.min_model_images) + ")";
      }
      continue;
    }
    result.models.push_back(std::move(model));
  }
  std::stable_sort(result.models.begin(), result.models.end(),
                   [](const MapperModel& a, const MapperModel& b) {
                     return a.registration_order.size() >
                            b.registration_order.size();
                   });
  for (ImageId id : remaining) {
    auto it = failures.find(id);
    result.unregistered[id] =
        it != failures.end()
            ? it->second
            : (init_failure.empty()
                   ? "not connected to any model"
                   : "not connected to any model; " + init_failure);
  }
  for (const auto& [id, why] : failures) {
    if (!result.unregistered.count(id) && !remaining.count(id)) {
      bool in_model = false;
      for (const MapperModel& m : result.models) {
        in_model = in_model || m.reconstruction.images().count(id);
      }
      if (!in_model) result.unregistered[id] = why;
    }
  }
  return result;
}

}  // namespace vantage
