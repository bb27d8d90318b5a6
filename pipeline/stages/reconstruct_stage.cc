#include "pipeline/stages/reconstruct_stage.h"

#include <cstdio>
#include <set>
#include <unordered_map>

#include "io/files/atomic_write.h"
#include "io/files/staged_output_folder.h"
#include "io/images/image_reader.h"
#include "io/workspace/workspace_lock.h"
#include "pipeline/base/error.h"
#include "pipeline/base/huge_pages.h"
#include "pipeline/base/process_memory.h"
#include "pipeline/base/stopwatch.h"
#include "pipeline/georeference/georeference_outputs.h"
#include "pipeline/sfm/reconstruction_report.h"
#include "pipeline/stages/image_masks.h"
#include "pipeline/stages/mapper_input_loader.h"
#include "pipeline/stages/model_export.h"
#include "pipeline/stages/shard_merge.h"
#include "pipeline/stages/video_frames_stage.h"

namespace vantage {

namespace {

nlohmann::json OptionsToJson(const ReconstructOptions& o,
                             const std::string& input_path) {
  nlohmann::json j;
  j["image_dir"] = input_path;
  j["output_dir"] = o.output_dir;
  j["workspace"] = o.workspace;
  j["features"] = o.features.Fingerprint();
  if (!o.features.mask_dir.empty()) j["masks"] = o.features.mask_dir;
  j["matching"] = o.matching.Fingerprint();
  j["mapper"] = MapperOptionsToJson(o);
  return j;
}

// " (NAME: reason; and N more)" for the images the feature stage could not
// use, so that the one line says why (blank, too small, not an image).
std::string WhyImagesFailed(const FeatureStageSummary& features) {
  if (features.failed.empty()) return "";
  const FailedImage& first = features.failed.front();
  const size_t more = features.failed.size() - 1;
  return " (" + first.name + ": " + first.reason +
         (more > 0 ? "; and " + std::to_string(more) + " more, listed above"
                   : "") +
         ")";
}

// Each input image's name by id.
std::unordered_map<ImageId, std::string> NamesById(const MapperInput& input) {
  std::unordered_map<ImageId, std::string> names;
  for (const MapperImage& image : input.images) {
    names[image.image_id] = image.name;
  }
  return names;
}

// The matching stage's diagnosis of an image (a copy, a panorama) says more
// than the mapper's reason when it has one.
const std::string& ReasonNotRegistered(const MatchingStageSummary& matching,
                                       ImageId id,
                                       const std::string& mapper_reason) {
  const auto it = matching.degenerate_images.find(id);
  return it != matching.degenerate_images.end() ? it->second : mapper_reason;
}

std::string Metres(double m) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f", m);
  return buf;
}

// The folder's image names and EXIF GPS fixes, for the georeference's
// checks before anything runs.
GeoreferenceImages ReadGeoreferenceImages(const std::string& dir,
                                          GeoreferenceMethod method) {
  GeoreferenceImages images;
  images.folder = dir;
  for (const std::string& path : ListImageFiles(dir)) {
    const std::string name = ImageNameInFolder(dir, path);
    images.names.push_back(name);
    if (method != GeoreferenceMethod::kGps) continue;
    const ExifInfo exif = ReadExif(path);
    if (!exif.has_gps) continue;
    if (!exif.has_gps_altitude) {
      ++images.gps_without_altitude;
      continue;
    }
    images.gps[name] = {exif.gps_latitude_deg, exif.gps_longitude_deg,
                        exif.gps_altitude_m};
  }
  return images;
}

}  // namespace

std::string ReconstructOptions::Check() const {
  if (image_dir.empty()) return "no image folder given";
  if (output_dir.empty()) return "no output folder given (-o)";
  if (std::string why = mapper.Check(); !why.empty()) return why;
  if (std::string why = global_mapper.Check(); !why.empty()) return why;
  if (std::string why = video.Check(); !why.empty()) return why;
  if (std::string why = georeference.Check(); !why.empty()) return why;
  return "";
}

void CheckImageFolderForReconstruction(const std::string& dir) {
  const std::vector<std::string> files = ListImageFiles(dir);
  if (files.empty()) {
    throw InputError(dir +
                     ": no images (.jpg, .jpeg, .png, .tif, .tiff) found");
  }
  if (files.size() == 1) {
    throw InputError(dir + ": only one image (" + files[0] +
                     "); a reconstruction needs at least two");
  }
}

nlohmann::json MapperOptionsToJson(const ReconstructOptions& o) {
  const MapperOptions& m = o.mapper;
  return {{"kind", ToString(o.mapper_choice)},
          {"cluster_images", o.global_mapper.cluster_images},
          {"cluster_overlap", o.global_mapper.cluster_overlap},
          {"init_min_inliers", m.init_min_inliers},
          {"init_min_angle_deg", m.init_min_angle_deg},
          {"triangulation_min_angle_deg", m.triangulation.min_angle_deg},
          {"triangulation_max_reprojection_px",
           m.triangulation.max_reprojection_px},
          {"registration_max_error_px", m.registration.max_error_px},
          {"registration_min_inliers", m.registration.min_inliers},
          {"filter_max_reprojection_px", m.filter_max_reprojection_px},
          {"filter_min_angle_deg", m.filter_min_angle_deg},
          {"local_ba_images", m.local_ba_images},
          {"local_ba_function_tolerance", m.local_ba_function_tolerance},
          {"global_ba_growth", m.global_ba_growth},
          {"refine_unknown_intrinsics", ToString(m.refine_unknown)},
          {"refine_known_intrinsics", ToString(m.refine_known)},
          {"loss", "huber"},
          {"loss_scale_px", m.loss_scale_px},
          {"ba_threads", m.ba_threads},
          {"seed", m.seed}};
}

ClusterModelStore ClusterStoreFor(const ReconstructOptions& options,
                                  const MapperInput& input) {
  nlohmann::json mapper = MapperOptionsToJson(options);
  mapper.erase("ba_threads");
  return ClusterModelStore(options.workspace, input, mapper.dump());
}

ReconstructOptions ResolveReconstructOptions(const ReconstructOptions& given) {
  if (std::string why = given.Check(); !why.empty()) throw InputError(why);
  ReconstructOptions options = given;
  if (options.workspace.empty()) {
    std::string out = options.output_dir;
    while (out.size() > 1 && out.back() == '/') out.pop_back();
    options.workspace = out + ".workspace";
  }
  if (!options.features.camera.intrinsics) {
    // Intrinsics from EXIF are priors to refine; only intrinsics the user
    // gave are held fixed by default.
    options.mapper.refine_known = options.mapper.refine_unknown;
  }
  options.features.image_dir = options.image_dir;
  options.features.workspace = options.workspace;
  options.features.progress = options.progress;
  // --overwrite replaces the output folder only: the workspace is a cache
  // that a re-run reuses (one made with other options is refused).
  options.features.overwrite = false;
  options.matching.workspace = options.workspace;
  options.matching.progress = options.progress;
  return options;
}

ReconstructSummary RunReconstruction(const ReconstructOptions& given,
                                     std::ostream& log) {
  ReconstructOptions options = ResolveReconstructOptions(given);
  const Stopwatch start;
  // Messages name the input as given, the video rather than its frames.
  const std::string input_path = options.image_dir;
  const bool video = IsVideoInput(input_path);
  if (video) {
    CheckVideoDecodes(input_path);
  } else {
    CheckImageFolderForReconstruction(input_path);
  }
  if (!options.features.mask_dir.empty()) {
    if (video) {
      throw InputError(input_path +
                       ": --masks is for a folder of images (DIR/NAME.png "
                       "per image), not for a video");
    }
    // Before the workspace and the output folder are made, so that a bad
    // mask leaves nothing behind (the feature stage checks them again).
    const std::vector<std::string> paths =
        WithoutMaskFiles(ListImageFiles(input_path), options.features.mask_dir);
    FindImageMasks(options.features.mask_dir, input_path, paths, paths,
                   options.features.num_threads);
  }
  // A georeference that cannot work fails here, before hours of work.
  if (video && options.georeference.method != GeoreferenceMethod::kNone) {
    throw InputError(input_path +
                     ": --georeference and --gcp need a folder of photos "
                     "(a video's frames carry no EXIF GPS nor names to mark)");
  }
  const PreparedGeoreference georeference = PrepareGeoreference(
      options.georeference,
      video || options.georeference.method == GeoreferenceMethod::kNone
          ? GeoreferenceImages{}
          : ReadGeoreferenceImages(input_path, options.georeference.method));
  // One process at a time on the workspace, for the whole run (the stages
  // below open it one after another).
  const auto workspace_lock = WorkspaceLock::Acquire(options.workspace);
  StagedOutputFolder output(options.output_dir, options.overwrite);
  if (options.merge_shards_first) {
    MergeShards(options.workspace, log, options.progress);
  }

  nlohmann::json report;
  report["vantage_version"] = "0.1.0";
  if (video) {
    const VideoFramesStageSummary frames = RunVideoFramesStage(
        {input_path, options.workspace, options.video, options.progress}, log);
    report["video"] = frames.frames.ToJson();
    report["video"]["reused"] = frames.reused;
    report["stages"]["video"] = {
        {"seconds", frames.measure_seconds + frames.write_seconds},
        {"measure_and_select_seconds", frames.measure_seconds},
        {"write_seconds", frames.write_seconds}};
    options.image_dir = frames.frames.frames_dir;
    options.features.camera.single_camera = true;
    if (options.matching.selection == PairSelection::kAuto) {
      options.matching.selection = PairSelection::kSequential;
    }
  }
  report["options"] = OptionsToJson(options, input_path);
  report["options"]["georeference"] = {
      {"method", ToString(options.georeference.method)},
      {"gcp_file", options.georeference.gcp_file},
      {"gcp_checks", options.georeference.gcp_checks},
      {"gps_inlier_m", options.georeference.gps_inlier_m},
      {"gcp_inlier_m", options.georeference.gcp_inlier_m},
      {"gcp_sigma_m", options.georeference.gcp_sigma_m},
      {"crs", options.georeference.crs}};

  // Features and matching, resumable in the workspace (a video's frames
  // folder is known only now).
  options.features.image_dir = options.image_dir;
  const FeatureStageSummary features = RunFeatureStage(options.features, log);
  report["stages"]["features"] = features.ToJson();
  if (features.images_in_workspace < 2) {
    throw InputError(input_path + ": only " +
                     std::to_string(features.images_in_workspace) +
                     " readable image(s); a reconstruction needs two" +
                     WhyImagesFailed(features));
  }
  const MatchingStageSummary matching = RunMatchingStage(options.matching, log);
  report["stages"]["matching"] = matching.ToJson();

  // Mapping (and what follows), without the huge pages that served the
  // features.
  const ScopedNoHugePages no_huge_pages;
  const Stopwatch mapping_start;
  MapperInput input;
  {
    WorkspaceDatabase db(options.workspace,
                         WorkspaceDatabase::OpenMode::kExisting);
    input = LoadMapperInput(db);
  }
  Progress progress("mapper", "images registered", input.images.size(), log,
                    options.progress);
  MapperCallbacks callbacks;
  // Per registered image, the mapper's time since the previous one (its
  // registration, triangulation and the adjustments it triggered) and the
  // model's size then: how the cost per image grows with the model.
  nlohmann::json image_times = nlohmann::json::array();
  Stopwatch since_last_registration;
  callbacks.on_registered = [&](size_t registered, size_t,
                                const std::string& name) {
    progress.Update(registered);
    image_times.push_back({{"name", name},
                           {"model_images", registered},
                           {"seconds", since_last_registration.Lap()}});
  };
  callbacks.on_note = [&](const std::string& text) { progress.Info(text); };
  const std::string checkpoint_dir = options.workspace + "/checkpoint";
  callbacks.on_global_ba = [&](const Reconstruction& rec, size_t model) {
    // A crash or a collapse later in the run keeps the model built so far.
    ExportModel(rec, checkpoint_dir + "/model-" + std::to_string(model), false);
  };
  const MapperChoice mapper_used = ResolveMapperChoice(
      options.mapper_choice, input,
      video || matching.selection_used == PairSelection::kSequential);
  progress.Info(
      std::string("mapper: ") + ToString(mapper_used) +
      (options.mapper_choice == MapperChoice::kAuto
           ? " (auto, for " + std::to_string(input.images.size()) + " images)"
           : std::string()));
  report["options"]["mapper"]["used"] = ToString(mapper_used);
  // Clusters mapped by their own jobs, or before this run was killed, are
  // read back; those mapped here are kept for a rerun. The store is made
  // again for the input read after the connectivity repair.
  std::optional<ClusterModelStore> clusters;
  const bool clustered = mapper_used == MapperChoice::kClustered;
  if (clustered) {
    clusters.emplace(ClusterStoreFor(options, input));
    callbacks.find_cluster_result = [&](const std::vector<ImageId>& c) {
      return clusters->Find(c);
    };
    callbacks.on_cluster_mapped = [&](const std::vector<ImageId>& c,
                                      const MapperResult& r) {
      clusters->Keep(c, r);
    };
  }
  MapperResult result = RunMapper(input, mapper_used, options.mapper,
                                  options.global_mapper, callbacks);
  // Images the mapper left outside its largest model, when retrieval chose
  // the pairs: match them with more of their ranked neighbours in the
  // model (the connectivity repair) and map once more if that verified
  // anything new. Unlike photos of one place rank each other low, so a
  // fixed k leaves them out; the extra pairs go only to those images.
  // A new model can take in images that bring their own neighbours, so
  // this repeats while a repair matches new pairs, up to
  // kMaxMappingRepairs times (each costs a mapping): otherwise a rerun on
  // the finished workspace would find the next round's pairs and give
  // another model (an internet-like folder of 60 photos: 42 + 10 images
  // after one round, all 56 placeable in one model after the next). The
  // last mapping is the answer even if an earlier one placed more: it is
  // the mapping of the workspace as left, so a rerun, or a run resumed
  // after a kill, maps the same input and gives the same bits, as long as
  // the rounds stopped before the cap (the round count is not kept in the
  // workspace: on one whose repairs reached the cap, a rerun does one more).
  constexpr int kMaxMappingRepairs = 3;
  std::unordered_map<ImageId, std::string> name_of = NamesById(input);
  for (int repair = 0; repair < kMaxMappingRepairs; ++repair) {
    std::set<std::string> unplaced;
    for (const auto& [id, why] : result.unregistered) {
      unplaced.insert(name_of[id]);
    }
    for (size_t m = 1; m < result.models.size(); ++m) {
      for (const auto& [id, image] : result.models[m].reconstruction.images()) {
        unplaced.insert(image.name);
      }
    }
    if (unplaced.empty() || options.matching.retrieval.repair_depth <= 0 ||
        matching.selection_used != PairSelection::kRetrieval) {
      break;
    }
    MatchingStageOptions again = options.matching;
    again.unplaced_images = unplaced;
    const MatchingStageSummary repaired = RunMatchingStage(again, log);
    if (repaired.pairs_from_repair == 0 || repaired.pairs_tried == 0) break;
    progress.Info("mapper: " + std::to_string(unplaced.size()) +
                  " images outside the largest model: " +
                  std::to_string(repaired.pairs_tried) +
                  " more pairs matched for them; mapping again");
    report["stages"]["matching"] = repaired.ToJson();
    report["stages"]["matching"]["repair_for_unplaced_images"] =
        static_cast<int>(unplaced.size());
    report["stages"]["matching"]["mapping_repairs"] = repair + 1;
    {
      WorkspaceDatabase db(options.workspace,
                           WorkspaceDatabase::OpenMode::kExisting);
      input = LoadMapperInput(db);
    }
    name_of = NamesById(input);
    image_times = nlohmann::json::array();
    if (clustered) clusters.emplace(ClusterStoreFor(options, input));
    result = RunMapper(input, mapper_used, options.mapper,
                       options.global_mapper, callbacks);
  }
  progress.Finish();
  if (!result.fallback_to_incremental.empty()) {
    report["options"]["mapper"]["used"] = ToString(MapperChoice::kIncremental);
    report["options"]["mapper"]["fallback_from_global"] =
        result.fallback_to_incremental;
  }
  const double mapping_seconds = mapping_start.Seconds();
  // The process's peak so far: the stages run one after another, so this
  // is the mapping stage's unless an earlier stage peaked higher.
  const double mapping_peak_mb = PeakMemoryBytes() / 1048576.0;

  nlohmann::json unregistered = nlohmann::json::array();
  for (const auto& [id, mapper_why] : result.unregistered) {
    const std::string& why = ReasonNotRegistered(matching, id, mapper_why);
    const std::string& name = name_of[id];
    unregistered.push_back({{"name", name}, {"reason", why}});
    progress.Note("not registered: " + name + ": " + why);
  }
  for (const FailedImage& f : features.failed) {
    unregistered.push_back({{"name", f.name}, {"reason", f.reason}});
  }
  if (result.models.empty()) {
    std::string why =
        result.unregistered.empty()
            ? "no verified image pairs"
            : ReasonNotRegistered(matching, result.unregistered.begin()->first,
                                  result.unregistered.begin()->second);
    throw ReconstructionFailure("no model could be built from " + input_path +
                                ": " + why);
  }

  // The largest model into the local frame (the others keep the mapper's).
  if (georeference.options.method != GeoreferenceMethod::kNone) {
    const Stopwatch georeference_start;
    report["georeference"] =
        Georeference(georeference, &result.models[0].reconstruction);
    report["georeference"]["seconds"] = georeference_start.Seconds();
    const nlohmann::json& g = report["georeference"];
    if (g.contains("gps")) {
      progress.Info(
          "georeference: " + std::to_string(g["gps"]["inliers"].get<int>()) +
          " of " + std::to_string(g["gps"]["registered_with_gps"].get<int>()) +
          " GPS fixes agree, RMS " + Metres(g["gps"]["rms_m"].get<double>()) +
          " m");
    } else if (g.contains("gcp")) {
      progress.Info("georeference: control RMS " +
                    Metres(g["gcp"]["control_rms_m"].get<double>()) +
                    " m, check RMS " +
                    Metres(g["gcp"]["check_rms_m"].get<double>()) + " m");
    }
  }

  // Output: the largest model at the top, every model under models/N.
  const Stopwatch export_start;
  nlohmann::json models = nlohmann::json::array();
  for (size_t i = 0; i < result.models.size(); ++i) {
    const MapperModel& model = result.models[i];
    ExportModel(model.reconstruction,
                output.path() + "/models/" + std::to_string(i),
                options.ply_with_cameras);
    nlohmann::json m = ModelToJson(model, input);
    m["folder"] = "models/" + std::to_string(i);
    models.push_back(m);
  }
  ExportModel(result.models[0].reconstruction, output.path(),
              options.ply_with_cameras);
  WriteGeoreferenceOutputs(georeference, result.models[0].reconstruction,
                           output.path());
  if (options.write_extra_outputs) {
    options.write_extra_outputs(result.models[0].reconstruction, output.path());
  }

  const ModelStatistics stats =
      ComputeModelStatistics(result.models[0].reconstruction);
  report["images_total"] = input.images.size() + features.failed.size();
  report["images_registered"] = stats.registered_images;
  report["images_not_registered"] = unregistered;
  report["points"] = stats.points;
  report["observations"] = stats.observations;
  report["mean_track_length"] = stats.mean_track_length;
  report["mean_reprojection_error_px"] = stats.mean_reprojection_px;
  report["median_reprojection_error_px"] = stats.median_reprojection_px;
  report["mean_point_reprojection_error_px"] = stats.mean_point_reprojection_px;
  report["tracks"] = result.num_tracks;
  report["matches_left_out_of_tracks"] = result.num_conflicting_matches;
  report["models"] = models;
  const size_t registered_all = image_times.size();
  report["stages"]["mapping"] = {
      {"seconds", mapping_seconds},
      {"seconds_per_registered_image",
       registered_all > 0 ? mapping_seconds / registered_all : 0.0},
      {"peak_memory_mb", mapping_peak_mb},
      {"images", image_times}};
  if (!result.cluster_images.empty()) {
    report["stages"]["mapping"]["clusters"] = {
        {"images", result.cluster_images},
        {"overlap_images", result.cluster_overlap_images},
        {"mapped_before", result.clusters_mapped_before}};
  }
  report["stages"]["features"]["seconds_per_image"] =
      features.images_extracted > 0
          ? features.seconds / features.images_extracted
          : 0.0;
  report["stages"]["export"] = {{"seconds", export_start.Seconds()}};
  report["total_seconds"] = start.Seconds();
  report["peak_memory_mb"] = PeakMemoryBytes() / 1e6;
  WriteFileAtomically(output.path() + "/report.json", report.dump(2) + "\n");
  output.Commit();

  ReconstructSummary summary;
  summary.num_models = result.models.size();
  summary.registered = stats.registered_images;
  summary.total_images = input.images.size() + features.failed.size();
  summary.points = stats.points;
  summary.mean_reprojection_px = stats.mean_reprojection_px;
  summary.output_dir = output.final_path();
  summary.points_ply = output.final_path() + "/points.ply";
  return summary;
}

}  // namespace vantage
