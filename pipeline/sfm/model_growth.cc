#include "pipeline/sfm/model_growth.h"

#include "pipeline/base/stopwatch.h"

#include <algorithm>
#include <cstdio>

#include "pipeline/sfm/model_alignment.h"

namespace vantage::internal {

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

// Registers images into `builder` until none can be added: the normal
// pass first; when it is stuck, a relaxed pass; when that is stuck too,
// re-triangulation, and both again while anything changed. An image is
// retried only once it sees more of the model than when it last failed,
// so the loop ends.
class ModelGrower {
 public:
  ModelGrower(internal::ModelBuilder& builder, const MapperOptions& options,
              const MapperCallbacks& callbacks, size_t model_index,
              size_t total_images, std::map<ImageId, std::string>* failures)
      : builder_(builder),
        options_(options),
        callbacks_(callbacks),
        model_index_(model_index),
        total_images_(total_images),
        failures_(failures),
        last_global_(builder.num_registered()) {}

  void Grow() {
    for (ImageId id : builder_.order()) Report(id);
    // Each stuck round adjusts the whole model: a few are enough for the
    // new points to settle, and the cap bounds the time if filtering and
    // re-triangulation keep trading the same few points.
    constexpr int kMaxStuckRounds = 5;
    for (int stuck = 0; stuck < kMaxStuckRounds;) {
      if (RegisterOne(false) || RegisterOne(true)) {
        stuck = 0;
        continue;
      }
      // Stuck: complete the tracks with what the model now knows, and try
      // again if that gave any image more to go on. With no image left
      // to try, the final refinement does this anyway.
      if (builder_.NextImages(options_.relaxed_registration.min_inliers)
              .empty()) {
        break;
      }
      ++stuck;
      builder_.AdjustGlobally(false);
      builder_.FilterPoints(AllRegistered());
      builder_.Retriangulate();
      if (!AnyImageSeesMore()) break;
    }
  }

  int relaxed_registrations() const { return relaxed_; }

 private:
  std::set<ImageId> AllRegistered() const {
    return {builder_.order().begin(), builder_.order().end()};
  }

  void Report(ImageId id) {
    if (callbacks_.on_registered) {
      callbacks_.on_registered(builder_.num_registered(), total_images_,
                               builder_.reconstruction().image(id).name);
    }
  }

  // Whether an image the relaxed pass would consider now sees more than
  // when it last failed (every candidate has failed it once the pass
  // returned false).
  bool AnyImageSeesMore() const {
    for (ImageId id :
         builder_.NextImages(options_.relaxed_registration.min_inliers)) {
      const size_t seen = builder_.VisiblePoints(id).size();
      auto it = tried_relaxed_.find(id);
      if (it == tried_relaxed_.end() || seen > it->second) return true;
    }
    return false;
  }

  // One image registered, triangulated and adjusted; false if none could.
  bool RegisterOne(bool relaxed) {
    const AbsolutePoseOptions& pnp =
        relaxed ? options_.relaxed_registration : options_.registration;
    auto& tried = relaxed ? tried_relaxed_ : tried_normal_;
    for (ImageId id : builder_.NextImages(pnp.min_inliers)) {
      const size_t seen = builder_.VisiblePoints(id).size();
      if (auto it = tried.find(id); it != tried.end() && seen <= it->second) {
        continue;  // nothing new to go on since it last failed
      }
      std::string why;
      if (!builder_.RegisterImage(
              id, pnp, relaxed ? options_.relaxed_min_spread : 0, &why)) {
        tried[id] = seen;
        // The normal pass's reason is the more telling one.
        if (!relaxed || !failures_->count(id)) (*failures_)[id] = why;
        continue;
      }
      failures_->erase(id);
      relaxed_ += relaxed;
      builder_.TriangulateImage(id);
      builder_.AdjustLocally(id);
      Report(id);
      MaybeAdjustGlobally();
      return true;  // re-rank: the model changed
    }
    return false;
  }

  void MaybeAdjustGlobally() {
    if (builder_.num_registered() <
        last_global_ * (1.0 + options_.global_ba_growth) + 1) {
      return;
    }
    builder_.AdjustGlobally(false);
    builder_.FilterPoints(AllRegistered());
    builder_.Retriangulate();
    last_global_ = builder_.num_registered();
    if (callbacks_.on_global_ba) {
      callbacks_.on_global_ba(builder_.reconstruction(), model_index_);
    }
  }

  internal::ModelBuilder& builder_;
  const MapperOptions& options_;
  const MapperCallbacks& callbacks_;
  size_t model_index_;
  size_t total_images_;
  std::map<ImageId, std::string>* failures_;
  size_t last_global_;
  int relaxed_ = 0;
  // Per image, how many model points it saw when the pass last failed.
  std::map<ImageId, size_t> tried_normal_, tried_relaxed_;
};

// The images of every model, with their poses.
std::map<ImageId, Pose> Poses(const Reconstruction& rec) {
  std::map<ImageId, Pose> poses;
  for (const auto& [id, image] : rec.images()) {
    if (image.registered) poses[id] = image.pose;
  }
  return poses;
}

// Tries to merge two models; the merged one (grown further) replaces the
// first. True if it did.
bool TryMerge(const MapperInput& input, const TrackSet& tracks,
              const MapperOptions& options, const MapperCallbacks& callbacks,
              const std::set<ImageId>& unused, std::vector<MapperModel>* models,
              size_t a, size_t b, std::map<ImageId, std::string>* failures) {
  MapperModel& target = (*models)[a];
  MapperModel& source = (*models)[b];
  ModelAlignmentOptions align;
  align.max_reprojection_px = options.merge_max_reprojection_px;
  align.min_inliers = options.merge_min_inliers;
  align.seed = static_cast<uint32_t>(options.seed);
  const ModelAlignment alignment =
      AlignModels(target.reconstruction, source.reconstruction, tracks, align);
  if (!alignment.aligned) return false;
  std::map<ImageId, Pose> poses = Poses(target.reconstruction);
  for (const auto& [id, pose] : Poses(source.reconstruction)) {
    poses.emplace(id, alignment.source_to_target.Apply(pose));
  }
  std::set<ImageId> allowed = unused;
  for (const auto& [id, pose] : poses) allowed.insert(id);
  char text[256];
  std::snprintf(text, sizeof text,
                "merged models of %zu and %zu images (%d of %d shared points "
                "aligned within %.1f px)",
                target.registration_order.size(),
                source.registration_order.size(), alignment.inliers,
                alignment.shared_points, options.merge_max_reprojection_px);
  Note(callbacks, std::string("mapper: ") + text);
  // The larger model's refined intrinsics are the starting point.
  internal::ModelBuilder builder(input, tracks, allowed, options,
                                 &target.reconstruction.cameras());
  builder.InitializeFromPoses(poses);
  MapperModel merged =
      GrowModel(builder, options, callbacks, a, input.images.size(), failures);
  merged.origin = target.origin;
  merged.init_relaxation = target.init_relaxation;
  merged.relaxed_registrations +=
      target.relaxed_registrations + source.relaxed_registrations;
  merged.merges = target.merges;
  merged.merges.insert(merged.merges.end(), source.merges.begin(),
                       source.merges.end());
  merged.merges.push_back(text);
  (*models)[a] = std::move(merged);
  models->erase(models->begin() + b);
  return true;
}

std::set<ImageId> ImagesInNoModel(const MapperInput& input,
                                  const std::vector<MapperModel>& models) {
  std::set<ImageId> out;
  for (const MapperImage& image : input.images) out.insert(image.image_id);
  for (const MapperModel& m : models) {
    for (ImageId id : m.registration_order) out.erase(id);
  }
  return out;
}

}  // namespace

void Note(const MapperCallbacks& callbacks, const std::string& text) {
  if (callbacks.on_note) callbacks.on_note(text);
}  // Grows one model, refines it and turns it into a MapperModel.
MapperModel GrowModel(internal::ModelBuilder& builder,
                      const MapperOptions& options,
                      const MapperCallbacks& callbacks, size_t model_index,
                      size_t total_images,
                      std::map<ImageId, std::string>* failures) {
  ModelGrower grower(builder, options, callbacks, model_index, total_images,
                     failures);
  Stopwatch step;
  grower.Grow();
  const double grow_seconds = step.Lap();
  // Final refinement: adjust, clean, fill in, adjust with covariance.
  const std::set<ImageId> all(builder.order().begin(), builder.order().end());
  builder.AdjustGlobally(false);
  builder.FilterPoints(all);
  builder.Retriangulate();
  const double first_seconds = step.Lap();
  builder.AdjustGlobally(false);
  builder.FilterPoints(all);
  // Images whose own camera the adjustment left implausible go out; the
  // last adjustment refines the intrinsics again, so it is checked once
  // more and, if that takes images out, runs once more.
  auto take_out_implausible = [&]() {
    const size_t taken_out = builder.DeregisterImplausibleImages(failures);
    if (taken_out == 0) return false;
    // Points that lost those images' rays may now be too narrow.
    builder.FilterPoints(
        std::set<ImageId>(builder.order().begin(), builder.order().end()));
    Note(callbacks, "mapper: model " + std::to_string(model_index) + ": " +
                        std::to_string(taken_out) +
                        " image(s) taken out: their own camera's refined "
                        "intrinsics are not a physical camera's");
    return true;
  };
  take_out_implausible();
  const double second_seconds = step.Lap();
  builder.AdjustGlobally(true);
  if (take_out_implausible()) builder.AdjustGlobally(true);
  char timing[240];
  std::snprintf(timing, sizeof timing,
                "mapper: model %zu: growth %.1f s, final refinement %.1f + "
                "%.1f s, last adjustment with covariance %.1f s",
                model_index, grow_seconds, first_seconds, second_seconds,
                step.Lap());
  Note(callbacks, timing);
  // Images never tried had too few 2D-3D correspondences: say how few.
  for (const auto& [id, image] : builder.reconstruction().images()) {
    if (image.registered || failures->count(id)) continue;
    const size_t seen = builder.VisiblePoints(id).size();
    if (seen == 0) continue;  // not connected: said later
    (*failures)[id] =
        "sees only " + std::to_string(seen) + " points of model " +
        std::to_string(model_index) + " (registration needs " +
        std::to_string(options.relaxed_registration.min_inliers) + ")";
  }

  MapperModel model;
  model.registration_order = builder.order();
  model.final_ba = builder.last_global_ba();
  model.relaxed_registrations = grower.relaxed_registrations();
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

// Largest first; ties keep their order.
void SortLargestFirst(std::vector<MapperModel>* models) {
  std::stable_sort(models->begin(), models->end(),
                   [](const MapperModel& a, const MapperModel& b) {
                     return a.registration_order.size() >
                            b.registration_order.size();
                   });
}

// Merges models pairwise, largest first, until no pair aligns.
void MergeModels(const MapperInput& input, const TrackSet& tracks,
                 const MapperOptions& options, const MapperCallbacks& callbacks,
                 std::vector<MapperModel>* models,
                 std::map<ImageId, std::string>* failures) {
  bool merged = true;
  while (merged) {
    merged = false;
    SortLargestFirst(models);
    for (size_t a = 0; a < models->size() && !merged; ++a) {
      for (size_t b = a + 1; b < models->size() && !merged; ++b) {
        merged =
            TryMerge(input, tracks, options, callbacks,
                     ImagesInNoModel(input, *models), models, a, b, failures);
      }
    }
  }
}

void FinishMapperResult(const MapperInput& input, const MapperOptions& options,
                        std::vector<MapperModel> models,
                        std::map<ImageId, std::string> failures,
                        const std::string& init_failure, MapperResult* result) {
  SortLargestFirst(&models);
  for (MapperModel& model : models) {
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
    // An adjustment that collapsed (a wrong registration pulling an
    // unknown focal length away, say) leaves images seeing almost no
    // points: a pose that rests on fewer points than registration needs
    // is no pose, and a model whose typical image is such is no model.
    std::vector<int> seen;
    for (const auto& [id, image] : model.reconstruction.images()) {
      seen.push_back(NumPointsSeen(image));
    }
    std::nth_element(seen.begin(), seen.begin() + seen.size() / 2, seen.end());
    const int median_seen = seen.empty() ? 0 : seen[seen.size() / 2];
    if (median_seen < options.relaxed_registration.min_inliers) {
      for (ImageId id : model.registration_order) {
        failures[id] =
            "in a model whose images see a median " +
            std::to_string(median_seen) +
            " points after adjustment (registration needs " +
            std::to_string(options.relaxed_registration.min_inliers) +
            "): discarded";
      }
      continue;
    }
    result->models.push_back(std::move(model));
  }

  std::set<ImageId> in_a_model;
  for (const MapperModel& m : result->models) {
    for (ImageId id : m.registration_order) in_a_model.insert(id);
  }
  for (const MapperImage& image : input.images) {
    const ImageId id = image.image_id;
    if (in_a_model.count(id)) continue;
    auto it = failures.find(id);
    if (it != failures.end()) {
      result->unregistered[id] = it->second;
    } else {
      result->unregistered[id] =
          init_failure.empty() ? "not connected to any model"
                               : "not connected to any model; " + init_failure;
    }
  }
}

}  // namespace vantage::internal
