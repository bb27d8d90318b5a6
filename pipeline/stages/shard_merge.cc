#include "pipeline/stages/shard_merge.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>
#include <vector>

#include "io/workspace/workspace_database.h"
#include "io/workspace/workspace_report.h"
#include "pipeline/base/error.h"
#include "pipeline/base/progress.h"
#include "pipeline/stages/camera_prior.h"
#include "pipeline/stages/shard_spec.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

struct Shard {
  std::string stage;  // features or match
  ShardSpec spec;
  std::string folder;
  std::unique_ptr<WorkspaceDatabase> db;
};

// The shard folders under WORKSPACE/shards, by stage, in shard order.
std::vector<Shard> ListShards(const std::string& workspace) {
  std::vector<Shard> shards;
  const fs::path root = fs::path(workspace) / "shards";
  std::error_code error;
  if (!fs::is_directory(root, error)) return shards;
  for (const fs::directory_entry& entry : fs::directory_iterator(root)) {
    Shard shard;
    if (!entry.is_directory() ||
        !ParseShardFolderName(entry.path().filename().string(), &shard.stage,
                              &shard.spec)) {
      continue;  // not a shard folder
    }
    shard.folder = entry.path().string();
    if (shard.stage == "features" || shard.stage == "match") {
      shards.push_back(std::move(shard));
    }
  }
  std::sort(shards.begin(), shards.end(), [](const Shard& a, const Shard& b) {
    return std::tie(a.stage, a.spec.count, a.spec.index) <
           std::tie(b.stage, b.spec.count, b.spec.index);
  });
  return shards;
}

OptionsFingerprint StoredOptions(WorkspaceDatabase& db, const char* key) {
  const std::optional<std::string> text = db.ReadMeta(key);
  if (!text) return {};
  return nlohmann::json::parse(*text).get<OptionsFingerprint>();
}

// The names of the options two fingerprints disagree on, "masks, sigma".
std::string DifferingOptions(const OptionsFingerprint& a,
                             const OptionsFingerprint& b) {
  std::set<std::string> keys;
  for (const auto& [key, value] : a) keys.insert(key);
  for (const auto& [key, value] : b) keys.insert(key);
  std::string out;
  for (const std::string& key : keys) {
    const auto x = a.find(key);
    const auto y = b.find(key);
    if ((x == a.end()) != (y == b.end()) ||
        (x != a.end() && x->second != y->second)) {
      out += (out.empty() ? "" : ", ") + key;
    }
  }
  return out;
}

// Opens the shard and checks that it finished and is what its folder says.
void OpenFinishedShard(Shard* shard) {
  shard->db = std::make_unique<WorkspaceDatabase>(
      shard->folder, WorkspaceDatabase::OpenMode::kExisting);
  WorkspaceDatabase& db = *shard->db;
  if (db.ReadMeta("shard_stage").value_or("") != shard->stage ||
      db.ReadMeta("shard_index").value_or("") !=
          std::to_string(shard->spec.index) ||
      db.ReadMeta("shard_count").value_or("") !=
          std::to_string(shard->spec.count)) {
    throw InputError(db.path() + ": not the shard its folder names");
  }
  if (db.ReadMeta("shard_finished").value_or("") != "true") {
    throw InputError(db.path() +
                     ": the shard has not finished (still running, killed "
                     "or requeued): rerun it, then merge");
  }
}

// `main` is null when the workspace does not exist yet.
void CheckFeatureShards(std::vector<Shard*>& shards, WorkspaceDatabase* main) {
  const int count = shards.front()->spec.count;
  std::set<int> present;
  for (Shard* s : shards) {
    if (s->spec.count != count) {
      throw InputError(s->folder + ": features shards of " +
                       std::to_string(count) + " and of " +
                       std::to_string(s->spec.count) +
                       " in one workspace; remove the set not wanted");
    }
    present.insert(s->spec.index);
  }
  std::string missing;
  for (int i = 0; i < count; ++i) {
    if (!present.count(i))
      missing += (missing.empty() ? "" : ", ") + std::to_string(i);
  }
  if (!missing.empty()) {
    throw InputError(fs::path(shards.front()->folder).parent_path().string() +
                     ": features shards missing: " + missing + " of 0.." +
                     std::to_string(count - 1));
  }
  const std::string first_source =
      shards.front()->db->ReadMeta("shard_source").value_or("");
  const std::string image_dir =
      main ? main->ReadMeta("image_dir").value_or(first_source) : first_source;
  const OptionsFingerprint first =
      StoredOptions(*shards.front()->db, "extraction_options");
  for (Shard* s : shards) {
    if (s->db->ReadMeta("shard_source").value_or("") != image_dir) {
      throw InputError(s->db->path() + ": a shard of " +
                       s->db->ReadMeta("shard_source").value_or("?") +
                       ", but the workspace is of " + image_dir);
    }
    const OptionsFingerprint options =
        StoredOptions(*s->db, "extraction_options");
    if (options != first) {
      throw InputError(s->db->path() +
                       ": extracted with other options than shard " +
                       std::to_string(shards.front()->spec.index) + " (" +
                       DifferingOptions(first, options) + ")");
    }
  }
  if (main == nullptr) return;
  try {
    main->CheckExtractionOptions(first);
  } catch (const InputError& e) {
    throw InputError(shards.front()->db->path() +
                     ": the shards' extraction options differ from the "
                     "workspace's: " +
                     e.what());
  }
}

void CheckMatchShards(const std::vector<Shard*>& shards,
                      WorkspaceDatabase& main) {
  std::string selection_id;
  main.ReadSelectedPairs(&selection_id);
  const OptionsFingerprint options = StoredOptions(main, "matching_options");
  for (Shard* s : shards) {
    if (s->db->ReadMeta("shard_source").value_or("") != selection_id) {
      throw InputError(s->db->path() +
                       ": cut from another pair selection than the "
                       "workspace's (`vantage match --select-only` ran "
                       "since); rerun the match shards");
    }
    if (StoredOptions(*s->db, "matching_options") != options) {
      throw InputError(s->db->path() +
                       ": matched with other options than the workspace's");
    }
  }
}

void MergeFeatures(const std::vector<Shard*>& shards, WorkspaceDatabase& main,
                   ShardMergeSummary* summary) {
  main.CheckExtractionOptions(
      StoredOptions(*shards.front()->db, "extraction_options"));
  if (!main.ReadMeta("image_dir")) {
    main.WriteMeta("image_dir",
                   shards.front()->db->ReadMeta("shard_source").value_or(""));
  }
  if (!main.ReadMeta("exifless_cameras")) {
    if (auto v = shards.front()->db->ReadMeta("exifless_cameras")) {
      main.WriteMeta("exifless_cameras", *v);
    }
  }
  std::set<std::string> have;
  for (const WorkspaceImage& image : main.ReadImages()) have.insert(image.name);
  std::map<std::string, WorkspaceCamera> by_key;
  CameraId next_camera = 1;
  for (WorkspaceCamera& c : main.ReadCameras()) {
    next_camera = std::max(next_camera, c.camera.camera_id + 1);
    const std::string key = c.grouping_key;
    by_key.emplace(key, std::move(c));
  }
  for (Shard* s : shards) {
    std::map<CameraId, WorkspaceCamera> cameras;
    for (WorkspaceCamera& c : s->db->ReadCameras()) {
      const CameraId id = c.camera.camera_id;
      cameras.emplace(id, std::move(c));
    }
    std::vector<WorkspaceImage> images = s->db->ReadImages();
    std::sort(images.begin(), images.end(),
              [](const auto& a, const auto& b) { return a.name < b.name; });
    for (const WorkspaceImage& image : images) {
      if (have.count(image.name)) {
        ++summary->images_already;
        continue;
      }
      const WorkspaceCamera& theirs = cameras.at(image.camera_id);
      auto known = by_key.find(theirs.grouping_key);
      if (known != by_key.end()) {
        // The shard's own first image may have sized a shared camera.
        const std::string why =
            WhyCannotShareCamera(known->second, image.width, image.height);
        if (!why.empty()) {
          main.RecordFailedImage({image.name, why, -1, 0});
          ++summary->failed_images_added;
          continue;
        }
      }
      WorkspaceCamera camera = theirs;
      if (known == by_key.end()) camera.camera.camera_id = next_camera++;
      WorkspaceImage row = image;
      row.camera_id = known != by_key.end() ? known->second.camera.camera_id
                                            : camera.camera.camera_id;
      ImageFeatures features;
      features.keypoints = s->db->ReadKeypoints(image.image_id);
      features.descriptors = s->db->ReadDescriptors(image.image_id);
      main.AddImage(known == by_key.end() ? &camera : nullptr, row, features);
      if (known == by_key.end()) by_key.emplace(camera.grouping_key, camera);
      have.insert(image.name);
      ++summary->images_added;
    }
    for (const FailedImage& f : s->db->ReadFailedImages()) {
      if (have.count(f.name)) continue;
      main.RecordFailedImage(f);
      ++summary->failed_images_added;
    }
  }
}

void MergeMatches(const std::vector<Shard*>& shards, WorkspaceDatabase& main,
                  ShardMergeSummary* summary) {
  // A shard's whole match of a pair the workspace holds only chained
  // (track closure) replaces it.
  std::set<PairId> have = main.ReadMatchedPairIds();
  constexpr size_t kBatch = 256;  // pairs per transaction
  for (Shard* s : shards) {
    std::vector<PairResult> batch;
    for (PairId id : s->db->ReadTriedPairIds()) {
      if (!have.insert(id).second) {
        ++summary->pairs_already;
        continue;
      }
      PairResult r;
      r.pair_id = id;
      r.matches = s->db->ReadMatches(id);
      r.geometry = *s->db->ReadTwoViewGeometry(id);
      batch.push_back(std::move(r));
      ++summary->pairs_added;
      if (batch.size() == kBatch) {
        main.WritePairResults(batch);
        batch.clear();
      }
    }
    if (!batch.empty()) main.WritePairResults(batch);
  }
}

}  // namespace

ShardMergeSummary MergeShards(const std::string& workspace, std::ostream& log,
                              ProgressMode progress) {
  Progress lines("merge", "shards", 0, log, progress);
  std::vector<Shard> shards = ListShards(workspace);
  if (shards.empty()) {
    throw InputError(workspace + ": no shards to merge (no " +
                     (fs::path(workspace) / "shards").string() +
                     "/STAGE-I-of-N folders)");
  }
  std::vector<Shard*> features, match;
  for (Shard& s : shards) {
    OpenFinishedShard(&s);
    (s.stage == "features" ? features : match).push_back(&s);
  }
  // Everything is checked before anything is written: a workspace that
  // does not exist yet is created only then.
  std::unique_ptr<WorkspaceDatabase> existing;
  if (!features.empty() &&
      !fs::exists(fs::path(workspace) / WorkspaceDatabase::kFileName)) {
    if (!match.empty()) {
      throw InputError(workspace +
                       ": match shards, but no workspace to merge them into");
    }
  } else {
    existing = std::make_unique<WorkspaceDatabase>(
        workspace, WorkspaceDatabase::OpenMode::kExisting);
  }
  if (!features.empty()) CheckFeatureShards(features, existing.get());
  if (!match.empty()) CheckMatchShards(match, *existing);
  if (!existing) {
    existing = std::make_unique<WorkspaceDatabase>(
        workspace, WorkspaceDatabase::OpenMode::kCreate);
  }
  WorkspaceDatabase& main = *existing;

  ShardMergeSummary summary;
  summary.features_shards = static_cast<int>(features.size());
  summary.match_shards = static_cast<int>(match.size());
  if (!features.empty()) MergeFeatures(features, main, &summary);
  if (!match.empty()) MergeMatches(match, main, &summary);
  summary.seconds = lines.ElapsedSeconds();
  UpdateWorkspaceReport(workspace, "merge",
                        {{"features_shards", summary.features_shards},
                         {"images_added", summary.images_added},
                         {"images_already", summary.images_already},
                         {"failed_images_added", summary.failed_images_added},
                         {"match_shards", summary.match_shards},
                         {"pairs_added", summary.pairs_added},
                         {"pairs_already", summary.pairs_already},
                         {"seconds", summary.seconds}});
  lines.Info("merge: " + std::to_string(summary.features_shards) +
             " features shards (" + std::to_string(summary.images_added) +
             " images added, " + std::to_string(summary.images_already) +
             " already in the workspace), " +
             std::to_string(summary.match_shards) + " match shards (" +
             std::to_string(summary.pairs_added) + " pairs added, " +
             std::to_string(summary.pairs_already) + " already there)");
  return summary;
}

}  // namespace vantage
