#include "pipeline/stages/feature_stage.h"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "features/extraction/image_usability.h"
#include "features/extraction/parallel_extraction.h"
#include "io/images/image_mask.h"
#include "io/images/image_reader.h"
#include "io/workspace/workspace_report.h"
#include "pipeline/base/error.h"
#include "pipeline/base/process_memory.h"
#include "pipeline/stages/colmap_database_transfer.h"
#include "pipeline/stages/option_text.h"
#include "pipeline/stages/shard_spec.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

// The file's size and modification time, to tell on a later run whether a
// bad image was replaced; -1 / 0 if it cannot be read.
FailedImage FailureOf(const std::string& path, const std::string& name,
                      const std::string& reason) {
  FailedImage failure{name, reason, -1, 0};
  struct stat st;
  if (stat(path.c_str(), &st) == 0) {
    failure.file_size = st.st_size;
    failure.file_mtime_ns =
        static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 +
        st.st_mtim.tv_nsec;
  }
  return failure;
}

// ExtractionResult::error is "PATH: reason"; the workspace keeps the reason.
std::string ReasonOf(const std::string& error, const std::string& path) {
  if (error.rfind(path + ": ", 0) == 0) return error.substr(path.size() + 2);
  return error;
}

// The workspace's cameras by grouping key; a key not seen yet gets a new
// camera with the next id, stored with the first image that uses it.
class CameraAssigner {
 public:
  CameraAssigner(const CameraOptions& options,
                 std::vector<WorkspaceCamera> cameras)
      : options_(options) {
    for (WorkspaceCamera& c : cameras) Add(std::move(c));
  }

  const WorkspaceCamera* Find(const ImageInfo& info) const {
    const auto it = by_key_.find(CameraGroupingKey(options_, info));
    return it == by_key_.end() ? nullptr : &it->second;
  }
  WorkspaceCamera New(const ImageInfo& info) const {
    return MakeCamera(options_, info, next_id_);
  }
  void Add(WorkspaceCamera camera) {  // once it is in the workspace
    next_id_ = std::max(next_id_, camera.camera.camera_id + 1);
    const std::string key = camera.grouping_key;
    by_key_.emplace(key, std::move(camera));
  }

 private:
  const CameraOptions& options_;
  std::map<std::string, WorkspaceCamera> by_key_;
  CameraId next_id_ = 1;
};

// Which images this run extracts: not those already in the workspace, nor
// bad ones whose file did not change since they failed.
struct ExtractionPlan {
  std::vector<std::string> todo;  // paths, in name order
  std::vector<FailedImage> not_retried;
  int skipped = 0;
};

ExtractionPlan PlanExtraction(const std::string& image_dir,
                              const std::vector<std::string>& paths,
                              WorkspaceDatabase& db) {
  std::set<std::string> done;
  for (const WorkspaceImage& image : db.ReadImages()) done.insert(image.name);
  std::map<std::string, FailedImage> failed_before;
  for (FailedImage& f : db.ReadFailedImages()) {
    const std::string name = f.name;
    failed_before.emplace(name, std::move(f));
  }
  ExtractionPlan plan;
  for (const std::string& path : paths) {
    const std::string name = ImageNameInFolder(image_dir, path);
    if (done.count(name)) {
      ++plan.skipped;
      continue;
    }
    const auto it = failed_before.find(name);
    if (it != failed_before.end()) {
      const FailedImage now = FailureOf(path, name, it->second.reason);
      if (now.file_size == it->second.file_size &&
          now.file_mtime_ns == it->second.file_mtime_ns) {
        plan.not_retried.push_back(it->second);
        continue;
      }
    }
    plan.todo.push_back(path);
  }
  return plan;
}

// Whether images without camera EXIF get a camera each
// (ExiflessImagesPerImage), decided from the whole folder's headers on
// the first run and kept in the workspace, so that a resumed or grown
// folder keeps its cameras.
bool ExiflessGrouping(const std::vector<std::string>& paths,
                      WorkspaceDatabase& db) {
  constexpr const char* kKey = "exifless_cameras";
  if (const std::optional<std::string> stored = db.ReadMeta(kKey)) {
    return *stored == "per_image";
  }
  std::vector<ExifInfo> exif;
  exif.reserve(paths.size());
  for (const std::string& path : paths) exif.push_back(ReadExif(path));
  const bool per_image = ExiflessImagesPerImage(exif);
  db.WriteMeta(kKey, per_image ? "per_image" : "by_size");
  return per_image;
}

// Writes each extraction result as it arrives (in name order): the image
// with its camera, or the failure.
class ImageCommitter {
 public:
  ImageCommitter(WorkspaceDatabase* db, const FeatureStageOptions& options,
                 const CameraOptions& camera_options, Progress* progress,
                 FeatureStageSummary* summary)
      : db_(db),
        image_dir_(options.image_dir),
        cameras_(camera_options, db->ReadCameras()),
        options_(options),
        camera_options_(camera_options),
        progress_(progress),
        summary_(summary) {}

  void Commit(const std::string& path, const ExtractionResult& result) {
    // Named by its path in the folder, which per-image cameras key on.
    ImageInfo info = result.info;
    info.name = ImageNameInFolder(image_dir_, path);
    if (!result.ok()) {
      Fail(path, ReasonOf(result.error, path));
    } else if (const std::string why = CannotShare(info); !why.empty()) {
      Fail(path, why);
    } else if (const std::string unusable = WhyUnusable(
                   result.info.width, result.info.height, result.features,
                   result.contrast, options_.sift, options_.min_keypoints);
               !unusable.empty()) {
      Fail(path, unusable);
    } else {
      const WorkspaceCamera* existing = cameras_.Find(info);
      const WorkspaceCamera camera =
          existing != nullptr ? *existing : cameras_.New(info);
      WorkspaceImage image;
      image.name = info.name;
      image.camera_id = camera.camera.camera_id;
      image.width = result.info.width;
      image.height = result.info.height;
      image.exif_json = ExifToJson(result.info.exif);
      db_->AddImage(existing != nullptr ? nullptr : &camera, image,
                    result.features);
      if (existing == nullptr) cameras_.Add(camera);
      ++summary_->images_extracted;
    }
    progress_->Advance();
  }

 private:
  // Why the image cannot use the one camera all images share (given
  // intrinsics, --single-camera); empty if it can or there is none yet.
  std::string CannotShare(const ImageInfo& info) const {
    const WorkspaceCamera* shared = cameras_.Find(info);
    if (shared == nullptr) return "";
    return WhyCannotShareCamera(*shared, info.width, info.height);
  }

  void Fail(const std::string& path, const std::string& reason) {
    const std::string name = ImageNameInFolder(image_dir_, path);
    const FailedImage failure = FailureOf(path, name, reason);
    db_->RecordFailedImage(failure);
    summary_->failed.push_back(failure);
    progress_->Note("features: bad image " + name + ": " + reason);
  }

  WorkspaceDatabase* db_;
  const std::string image_dir_;
  CameraAssigner cameras_;
  const FeatureStageOptions& options_;
  const CameraOptions& camera_options_;
  Progress* progress_;
  FeatureStageSummary* summary_;
};

// The fingerprint without its "masks" entry.
OptionsFingerprint WithoutMasks(OptionsFingerprint options) {
  options.erase("masks");
  return options;
}

// Opens (or creates) the workspace for extraction with `fingerprint`. One
// whose stored options differ from it only in the masks is rebuilt from
// scratch, as --overwrite would: every feature may have changed, and so
// every match (a changed mask is the user's edit, not a mistake to stop
// at). Any other difference is refused (CheckExtractionOptions).
std::unique_ptr<WorkspaceDatabase> OpenForExtraction(
    const std::string& folder, bool overwrite,
    const OptionsFingerprint& fingerprint, bool quiet, std::ostream& log,
    bool* reextracted, std::optional<std::string>* imported_from) {
  auto db = std::make_unique<WorkspaceDatabase>(
      folder, WorkspaceDatabase::OpenMode::kCreate, overwrite);
  // A workspace of COLMAP's features (import-colmap-db) keeps them: its
  // options are COLMAP's, not ours to check.
  *imported_from = db->ReadMeta(kImportedFromKey);
  if (*imported_from) return db;
  const std::optional<std::string> stored = db->ReadMeta("extraction_options");
  if (stored) {
    OptionsFingerprint before;
    try {
      before = nlohmann::json::parse(*stored).get<OptionsFingerprint>();
    } catch (const nlohmann::json::exception&) {
      // CheckExtractionOptions says what is wrong with it.
    }
    const auto masks = [](const OptionsFingerprint& o) {
      const auto it = o.find("masks");
      return it == o.end() ? std::string("none") : it->second;
    };
    if (!before.empty() && masks(before) != masks(fingerprint) &&
        WithoutMasks(before) == WithoutMasks(fingerprint)) {
      if (!quiet) {
        log << "features: " << folder
            << ": the masks changed since the workspace was extracted (masks "
            << masks(before).substr(0, 12) << " -> "
            << masks(fingerprint).substr(0, 12)
            << "): extracting every image again\n";
      }
      db.reset();  // releases the lock before the rebuild takes it again
      db = std::make_unique<WorkspaceDatabase>(
          folder, WorkspaceDatabase::OpenMode::kCreate, /*overwrite=*/true);
      *reextracted = true;
    }
  }
  db->CheckExtractionOptions(fingerprint);
  return db;
}

void FillFeatureCounts(WorkspaceDatabase& db, FeatureStageSummary* summary) {
  std::vector<int> counts;
  for (const WorkspaceImage& image : db.ReadImages()) {
    counts.push_back(image.num_keypoints);
    summary->features_total += image.num_keypoints;
  }
  summary->images_in_workspace = static_cast<int>(counts.size());
  summary->cameras_in_workspace = static_cast<int>(db.ReadCameras().size());
  if (counts.empty()) return;
  std::sort(counts.begin(), counts.end());
  summary->features_min = counts.front();
  summary->features_median = counts[counts.size() / 2];
  summary->features_max = counts.back();
}

// A workspace imported from a COLMAP database keeps COLMAP's features:
// ours, from another detector, would match nothing of theirs, and the
// matching stage leaves imported matches alone too. Photos of the folder
// not in the workspace are counted, not extracted.
FeatureStageSummary KeepImportedFeatures(WorkspaceDatabase& db,
                                         size_t images_found,
                                         const std::string& source,
                                         std::ostream& log, ProgressMode mode) {
  FeatureStageSummary summary;
  FillFeatureCounts(db, &summary);
  summary.images_found = static_cast<int>(images_found);
  summary.images_skipped = summary.images_in_workspace;
  Progress progress("features", "images", 0, log, mode);
  progress.Info("features: the workspace's " +
                std::to_string(summary.images_in_workspace) +
                " images and features were imported (" + source +
                "); not extracting");
  return summary;
}

}  // namespace

std::string FeatureStageOptions::Check() const {
  if (image_dir.empty()) return "IMAGES_DIR is required";
  if (workspace.empty()) return "-w WORKSPACE is required";
  if (num_threads < 1) return "--threads must be >= 1";
  if (min_keypoints < 0) return "min_keypoints must be >= 0";
  if (const std::string why = sift.Check(); !why.empty()) return why;
  return camera.Check();
}

OptionsFingerprint FeatureStageOptions::Fingerprint() const {
  std::string intrinsics = "none";
  if (camera.intrinsics) {
    const auto& k = *camera.intrinsics;
    intrinsics = OptionText(k[0]) + "," + OptionText(k[1]) + "," +
                 OptionText(k[2]) + "," + OptionText(k[3]);
  }
  return {
      {"max_features", std::to_string(sift.max_features)},
      {"max_orientations", std::to_string(sift.max_orientations)},
      {"max_image_size", std::to_string(sift.max_image_size)},
      {"root_sift", sift.root_sift ? "true" : "false"},
      {"octave_layers", std::to_string(sift.octave_layers)},
      {"contrast_threshold", OptionText(sift.contrast_threshold)},
      {"edge_threshold", OptionText(sift.edge_threshold)},
      {"sigma", OptionText(sift.sigma)},
      {"intrinsics", intrinsics},
      {"camera_model",
       ModelInfo(camera.intrinsics ? CameraModelId::kPinhole : camera.model)
           .name},
      {"single_camera",
       camera.single_camera || camera.intrinsics ? "true" : "false"},
  };
}

nlohmann::json FeatureStageSummary::ToJson() const {
  nlohmann::json failures = nlohmann::json::array();
  for (const FailedImage& f : failed) {
    failures.push_back({{"name", f.name}, {"reason", f.reason}});
  }
  nlohmann::json out = {{"images_found", images_found},
                        {"images_skipped", images_skipped},
                        {"images_extracted", images_extracted},
                        {"images_failed", failures},
                        {"images_in_workspace", images_in_workspace},
                        {"cameras_in_workspace", cameras_in_workspace},
                        {"features_per_image",
                         {{"min", features_min},
                          {"median", features_median},
                          {"max", features_max}}},
                        {"features_total", features_total},
                        {"seconds", seconds},
                        {"peak_memory_mb", peak_memory_mb}};
  if (!masks.dir.empty()) {
    out["masks"] = masks.ToJson();
    out["masks"]["reextracted_because_changed"] = reextracted_for_masks;
  }
  return out;
}

FeatureStageSummary RunFeatureStage(const FeatureStageOptions& options,
                                    std::ostream& log) {
  if (const std::string why = options.Check(); !why.empty()) {
    throw InputError("features: " + why);
  }
  const std::vector<std::string> paths =
      WithoutMaskFiles(ListImageFiles(options.image_dir), options.mask_dir);
  const std::string image_dir = fs::absolute(options.image_dir).string();
  // A shard writes a workspace of its own and extracts its block only.
  const std::string folder =
      options.shard ? ShardFolder(options.workspace, "features", *options.shard)
                    : options.workspace;
  std::vector<std::string> mine = paths;
  if (options.shard) {
    const auto [begin, end] = ShardBlock(paths.size(), *options.shard);
    mine.assign(paths.begin() + begin, paths.begin() + end);
  }
  // Every mask of the run is checked before the workspace is touched: a bad
  // one writes nothing.
  FeatureStageSummary summary;
  summary.masks = FindImageMasks(options.mask_dir, options.image_dir, paths,
                                 mine, options.num_threads);
  OptionsFingerprint fingerprint = options.Fingerprint();
  if (!summary.masks.digest.empty()) {
    fingerprint["masks"] = summary.masks.digest;
  }
  std::optional<std::string> imported_from;
  const std::unique_ptr<WorkspaceDatabase> opened =
      OpenForExtraction(folder, options.overwrite, fingerprint,
                        options.progress == ProgressMode::kQuiet, log,
                        &summary.reextracted_for_masks, &imported_from);
  WorkspaceDatabase& db = *opened;
  if (imported_from) {
    return KeepImportedFeatures(db, mine.size(), *imported_from, log,
                                options.progress);
  }
  db.WriteMeta("image_dir", image_dir);
  if (options.shard) BeginShard(db, "features", *options.shard, image_dir);

  const ExtractionPlan plan = PlanExtraction(options.image_dir, mine, db);
  CameraOptions camera = options.camera;
  camera.exifless_per_image = ExiflessGrouping(paths, db);
  summary.images_found = static_cast<int>(mine.size());
  summary.images_skipped = plan.skipped;

  Progress progress("features", "images", plan.todo.size(), log,
                    options.progress);
  const std::string block =
      options.shard ? "shard " + std::to_string(options.shard->index) + "/" +
                          std::to_string(options.shard->count) + ": " +
                          std::to_string(mine.size()) + " of the "
                    : "";
  progress.Info("features: " + block + std::to_string(paths.size()) +
                " images in " + options.image_dir + "; skipped " +
                std::to_string(plan.skipped) + " already extracted; " +
                std::to_string(plan.todo.size()) + " to extract");
  if (!options.mask_dir.empty() && !summary.masks.masked_share.empty()) {
    progress.Info(
        "features: masks from " + options.mask_dir + ": " +
        std::to_string(summary.masks.masked_share.size()) + " of " +
        std::to_string(mine.size()) +
        " images have one (DIR/NAME.png); the others are used whole, as "
        "COLMAP does");
  } else if (!options.mask_dir.empty() && !mine.empty()) {
    // Most likely masks named after the image without its suffix.
    const std::string first = ImageNameInFolder(options.image_dir, mine[0]);
    progress.Note("features: --masks " + options.mask_dir +
                  ": no image has a mask, so every image is used whole (the "
                  "mask of " +
                  first + " would be " + MaskPathFor(options.mask_dir, first) +
                  ")");
  }
  for (const FailedImage& f : plan.not_retried) {
    progress.Note("features: bad image " + f.name + ": " + f.reason +
                  " (failed before and unchanged; not retried)");
    summary.failed.push_back(f);
  }
  ImageCommitter committer(&db, options, camera, &progress, &summary);
  std::vector<std::string> mask_paths;
  for (const std::string& path : plan.todo) {
    mask_paths.push_back(
        summary.masks.PathOf(ImageNameInFolder(options.image_dir, path)));
  }
  ExtractImagesInParallel(plan.todo, mask_paths, options.sift,
                          options.num_threads,
                          [&](size_t index, ExtractionResult result) {
                            committer.Commit(plan.todo[index], result);
                          });
  progress.Finish();

  if (options.shard) FinishShard(db);
  FillFeatureCounts(db, &summary);
  summary.seconds = progress.ElapsedSeconds();
  summary.peak_memory_mb = PeakMemoryBytes() / 1048576.0;
  nlohmann::json report = summary.ToJson();
  report["image_dir"] = options.image_dir;
  report["threads"] = options.num_threads;
  report["options"] = fingerprint;
  if (options.shard) {
    report["shard"] = {{"index", options.shard->index},
                       {"count", options.shard->count}};
  }
  UpdateWorkspaceReport(folder, "features", report);
  return summary;
}

}  // namespace vantage
