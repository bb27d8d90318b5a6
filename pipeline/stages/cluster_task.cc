#include "pipeline/stages/cluster_task.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "io/images/image_reader.h"
#include "pipeline/base/error.h"
#include "pipeline/base/process_memory.h"
#include "pipeline/base/stopwatch.h"
#include "pipeline/sfm/clustered_mapper.h"
#include "pipeline/stages/mapper_input_loader.h"
#include "pipeline/stages/shard_merge.h"
#include "pipeline/stages/video_frames_stage.h"

namespace vantage {

ClusterTask ParseClusterTask(const std::string& text) {
  ClusterTask task;
  const size_t colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  const std::string rest =
      colon == std::string::npos ? "" : text.substr(colon + 1);
  if (kind == "select" && rest.empty()) {
    task.kind = ClusterTask::Kind::kSelect;
  } else if (kind == "prepare" && rest.empty()) {
    task.kind = ClusterTask::Kind::kPrepare;
  } else if (kind == "cluster" && !rest.empty()) {
    task.kind = ClusterTask::Kind::kCluster;
    task.shard = ParseShardSpec(rest);
  } else if (kind == "finish" && rest.empty()) {
    task.kind = ClusterTask::Kind::kFinish;
  } else if ((kind == "features" || kind == "match") && !rest.empty()) {
    task.kind = kind == "features" ? ClusterTask::Kind::kFeatures
                                   : ClusterTask::Kind::kMatch;
    task.shard = ParseShardSpec(rest);
  } else {
    throw InputError("--cluster-task '" + text +
                     "': expected features:I/N, select, match:I/N, prepare, "
                     "cluster:I/K or finish");
  }
  return task;
}

std::string ToString(const ClusterTask& task) {
  const std::string shard =
      std::to_string(task.shard.index) + "/" + std::to_string(task.shard.count);
  switch (task.kind) {
    case ClusterTask::Kind::kFeatures:
      return "features:" + shard;
    case ClusterTask::Kind::kSelect:
      return "select";
    case ClusterTask::Kind::kMatch:
      return "match:" + shard;
    case ClusterTask::Kind::kPrepare:
      return "prepare";
    case ClusterTask::Kind::kCluster:
      return "cluster:" + shard;
    case ClusterTask::Kind::kFinish:
      return "finish";
  }
  return "finish";
}

void CheckClusterInput(const std::string& image_dir) {
  if (IsVideoInput(image_dir)) {
    throw InputError(image_dir +
                     ": a video is reconstructed on one machine (its frames "
                     "are chosen in one pass); run it without --slurm");
  }
  CheckImageFolderForReconstruction(image_dir);
}

int ClusterTaskCount(const ReconstructOptions& options) {
  if (options.mapper_choice != MapperChoice::kClustered) return 0;
  const size_t images = ListImageFiles(options.image_dir).size();
  const int per = options.global_mapper.cluster_images;
  if (per < 2 || images <= static_cast<size_t>(per)) return 0;
  return static_cast<int>((images + per - 1) / per);
}

namespace {

// Maps cluster `index` of the partition and keeps its result, unless it
// is kept already (a task that ran before it was requeued).
void MapOneCluster(const ReconstructOptions& options, int index, int bound,
                   std::ostream& log) {
  if (options.mapper_choice != MapperChoice::kClustered) {
    throw InputError("--cluster-task cluster:I/K needs --mapper clustered");
  }
  MapperInput input;
  {
    WorkspaceDatabase db(options.workspace,
                         WorkspaceDatabase::OpenMode::kSnapshot);
    input = LoadMapperInput(db);
  }
  const std::vector<std::vector<ImageId>> clusters =
      ClustersToMap(input, options.mapper, options.global_mapper);
  const std::string which = "cluster " + std::to_string(index) +
                            " of at most " + std::to_string(bound) + ": ";
  if (clusters.size() <= 1 || static_cast<size_t>(index) >= clusters.size()) {
    log << which << "the partition made " << clusters.size()
        << " cluster(s); nothing to map\n";
    return;
  }
  const ClusterModelStore store = ClusterStoreFor(options, input);
  const std::vector<ImageId>& cluster = clusters[index];
  if (store.Find(cluster)) {
    log << which << "mapped before: " << store.PathFor(cluster) << "\n";
    return;
  }
  MapperCallbacks callbacks;
  callbacks.on_note = [&](const std::string& text) { log << text << "\n"; };
  const Stopwatch clock;
  const MapperResult result = MapCluster(input, cluster, options.mapper,
                                         options.global_mapper, callbacks);
  store.Keep(cluster, result);
  size_t registered = 0;
  for (const MapperModel& m : result.models) {
    registered += m.registration_order.size();
  }
  // What a cluster's job needs, for sizing jobs (README "Running on a
  // cluster"): its time and the process's peak memory.
  char figures[96];
  std::snprintf(figures, sizeof figures, " registered in %.1f s, peak %.0f MB",
                clock.Seconds(), PeakMemoryBytes() / 1048576.0);
  log << which << cluster.size() << " images, " << result.models.size()
      << " model(s), " << registered << figures << ": "
      << store.PathFor(cluster) << "\n";
}

}  // namespace

void RunClusterTask(const ReconstructOptions& given, const ClusterTask& task,
                    std::ostream& log) {
  if (task.kind == ClusterTask::Kind::kFinish) {
    throw std::logic_error(
        "RunClusterTask: a finish task is RunReconstruction");
  }
  CheckClusterInput(given.image_dir);
  const ReconstructOptions options = ResolveReconstructOptions(given);
  switch (task.kind) {
    case ClusterTask::Kind::kFeatures: {
      FeatureStageOptions features = options.features;
      features.shard = task.shard;
      RunFeatureStage(features, log);
      return;
    }
    case ClusterTask::Kind::kSelect: {
      MergeShards(options.workspace, log, options.progress);
      MatchingStageOptions matching = options.matching;
      matching.select_only = true;
      RunMatchingStage(matching, log);
      return;
    }
    case ClusterTask::Kind::kMatch: {
      MatchingStageOptions matching = options.matching;
      matching.shard = task.shard;
      RunMatchingStage(matching, log);
      return;
    }
    case ClusterTask::Kind::kPrepare: {
      // Shards to fold in, unless matching ran whole (by hand, one
      // machine) and left none.
      std::error_code error;
      if (std::filesystem::is_directory(
              std::filesystem::path(options.workspace) / "shards", error)) {
        MergeShards(options.workspace, log, options.progress);
      }
      RunMatchingStage(options.matching, log);
      return;
    }
    case ClusterTask::Kind::kCluster:
      MapOneCluster(options, task.shard.index, task.shard.count, log);
      return;
    case ClusterTask::Kind::kFinish:
      break;
  }
}

}  // namespace vantage
