#include "pipeline/stages/cluster_task.h"

#include <cstdio>
#include <stdexcept>

#include "pipeline/base/error.h"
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
  } else if (kind == "finish" && rest.empty()) {
    task.kind = ClusterTask::Kind::kFinish;
  } else if ((kind == "features" || kind == "match") && !rest.empty()) {
    task.kind = kind == "features" ? ClusterTask::Kind::kFeatures
                                   : ClusterTask::Kind::kMatch;
    task.shard = ParseShardSpec(rest);
  } else {
    throw InputError("--cluster-task '" + text +
                     "': expected features:I/N, select, match:I/N or finish");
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
    case ClusterTask::Kind::kFinish:
      break;
  }
}

}  // namespace vantage
